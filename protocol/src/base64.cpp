// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/base64.hpp"

#include <array>
#include <cstdint>
#include <fmt/core.h>

namespace tachy::protocol {

namespace {

constexpr std::string_view kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
constexpr std::uint8_t kInvalid = 0xff;

constexpr std::array<std::uint8_t, 256> make_decode_table() {
  std::array<std::uint8_t, 256> table{};
  table.fill(kInvalid);
  for (std::size_t i = 0; i < kAlphabet.size(); ++i) table[static_cast<unsigned char>(kAlphabet[i])] = static_cast<std::uint8_t>(i);
  return table;
}

constexpr std::array<std::uint8_t, 256> kDecode = make_decode_table();

std::string describe(char c) {
  const auto byte = static_cast<unsigned char>(c);
  if (byte >= 0x21 && byte < 0x7f) return fmt::format("'{}'", c);
  return fmt::format("byte 0x{:02x}", byte);
}

}  // namespace

std::string base64_encode(std::string_view bytes) {
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 3 <= bytes.size(); i += 3) {
    const std::uint32_t group = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16 |
                                static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8 |
                                static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[group >> 18 & 63];
    out += kAlphabet[group >> 12 & 63];
    out += kAlphabet[group >> 6 & 63];
    out += kAlphabet[group & 63];
  }
  const std::size_t rest = bytes.size() - i;
  if (rest > 0) {
    std::uint32_t group = static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])) << 16;
    if (rest == 2) group |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i + 1])) << 8;
    out += kAlphabet[group >> 18 & 63];
    out += kAlphabet[group >> 12 & 63];
    out += rest == 2 ? kAlphabet[group >> 6 & 63] : '=';
    out += '=';
  }
  return out;
}

std::variant<std::string, Base64Error> base64_decode(std::string_view text) {
  if (text.size() % 4 != 0) {
    return Base64Error{fmt::format("base64 length {} is not a multiple of 4", text.size())};
  }
  std::size_t padding = 0;
  if (!text.empty() && text.back() == '=') padding = text[text.size() - 2] == '=' ? 2 : 1;
  std::string out;
  out.reserve(base64_decoded_size_bound(text.size()));
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const std::size_t data_chars = last ? 4 - padding : 4;
    std::uint32_t group = 0;
    for (std::size_t k = 0; k < 4; ++k) {
      const char c = text[i + k];
      std::uint8_t value = 0;
      if (k < data_chars) {
        value = kDecode[static_cast<unsigned char>(c)];
        if (value == kInvalid) {
          return Base64Error{fmt::format("base64 offset {}: {} is not in the base64 alphabet{}", i + k, describe(c),
                                         c == '=' ? " here (padding only at the end)" : "")};
        }
      }
      group = group << 6 | value;
    }
    out += static_cast<char>(group >> 16 & 0xff);
    if (data_chars > 2) out += static_cast<char>(group >> 8 & 0xff);
    if (data_chars > 3) out += static_cast<char>(group & 0xff);
    // Canonical form: the bits after the last whole byte are zero, so one
    // payload has exactly one spelling.
    const std::uint32_t unused_mask = data_chars == 2 ? 0xffff : data_chars == 3 ? 0xff : 0;
    if ((group & unused_mask) != 0) {
      return Base64Error{fmt::format("base64 offset {}: the last group has non-zero padding bits", i)};
    }
  }
  return out;
}

}  // namespace tachy::protocol
