// SPDX-License-Identifier: Apache-2.0
// Base64 (RFC 4648 §4, the standard alphabet with '=' padding) for binary
// payloads inside JSON strings, such as a CAD file sent with cad.upload.
// Decoding is strict: a payload that is not canonical base64 is refused with
// the offset of the first bad character rather than silently repaired.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <variant>

namespace tachy::protocol {

struct Base64Error {
  std::string message;  ///< names the offset and what was wrong there
};

/// Encodes bytes; the result's length is 4·⌈n/3⌉.
std::string base64_encode(std::string_view bytes);

/// Decodes canonical base64: length a multiple of 4, only the standard
/// alphabet, padding only at the end, unused bits of the last group zero.
/// No whitespace or line breaks (JSON strings do not need them).
std::variant<std::string, Base64Error> base64_decode(std::string_view text);

/// Bytes base64_decode(text) yields for a text of this length (an upper
/// bound before padding is seen): lets a caller refuse an oversized payload
/// before decoding it.
constexpr std::size_t base64_decoded_size_bound(std::size_t text_length) { return text_length / 4 * 3; }

}  // namespace tachy::protocol
