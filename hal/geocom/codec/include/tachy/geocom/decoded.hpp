// SPDX-License-Identifier: Apache-2.0
// What a GeoCOM decoder returns: a value or a DecodeError saying which part of
// the line was wrong. Decoding never throws.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <variant>

#include "tachy/hal/error.hpp"
#include "tachy/hal/result.hpp"

namespace tachy::geocom {

enum class DecodeErrorKind {
  empty_line,        ///< nothing but terminators
  line_too_long,     ///< longer than kMaxLineLength
  bad_prefix,        ///< does not start with %R1Q, / %R1P,
  bad_header,        ///< the fields before ':' are missing or not integers
  missing_colon,     ///< no ':' between header and body
  missing_rc,        ///< a reply without its return code
  bad_checksum,      ///< the CRC field does not match the line
  bad_token,         ///< a value token is malformed (unterminated string, bad escape…)
  wrong_type,        ///< a value token is not of the type asked for
  out_of_range,      ///< a number does not fit the type asked for
  too_few_values,    ///< a reply carries fewer values than its RPC returns
  missing_value,     ///< a value index beyond the reply's values
};

/// Stable identifier, e.g. "bad_checksum".
std::string_view to_string(DecodeErrorKind kind);

struct DecodeError {
  DecodeErrorKind kind = DecodeErrorKind::bad_token;
  std::string message;  ///< for people: what was wrong and where
};

/// hal::ErrorCode::decode_error carrying the message.
hal::Error to_hal_error(const DecodeError& error);

/// A decoded value or why the bytes could not be decoded.
template <typename T>
using Decoded = hal::Result<T, DecodeError>;

}  // namespace tachy::geocom
