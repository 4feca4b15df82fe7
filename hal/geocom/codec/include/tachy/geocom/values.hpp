// SPDX-License-Identifier: Apache-2.0
// GeoCOM value tokens (geocom.md "Encoding", GeoCOM Reference Manual TPS1200
// v1.50 §2 "ASCII protocol"): integers decimal or 0x hex, booleans 0/1, enums
// as integers, doubles with a configured number of decimals (COM_SetDouble-
// Precision, 15 usual), bytes as 'HH', strings double-quoted with \ " % ~
// backslash-escaped and bytes outside 0x20–0x7E as \xNN.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

#include "tachy/geocom/decoded.hpp"

namespace tachy::geocom {

/// Digits after the decimal point GeoCOM instruments send by default.
inline constexpr int kDefaultDoubleDigits = 15;
/// COM_SetDoublePrecision accepts 0…15.
inline constexpr int kMaxDoubleDigits = 15;
/// Doubles at or above this magnitude are refused by the encoder: with 15
/// decimals they would exceed any real GeoCOM quantity and the line bound.
inline constexpr double kMaxEncodableMagnitude = 1e12;

/// Thrown by the encoders for values GeoCOM cannot carry (NaN, a digit count
/// outside 0…15, a line over the length bound). Programmer errors: a caller
/// that builds requests from user input checks first.
class EncodeError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A GeoCOM BYTE, sent as two hex digits in single quotes.
struct Byte {
  std::uint8_t value = 0;
  friend bool operator==(Byte, Byte) = default;
};

/// An integer sent as 0x hex (capability masks and the like).
struct Hex {
  std::uint32_t value = 0;
};

/// One parameter (or reply value) before encoding.
class Param {
 public:
  Param(int v) : value_(static_cast<std::int64_t>(v)) {}         // NOLINT: implicit by design
  Param(long v) : value_(static_cast<std::int64_t>(v)) {}        // NOLINT
  Param(long long v) : value_(static_cast<std::int64_t>(v)) {}   // NOLINT
  Param(unsigned v) : value_(static_cast<std::int64_t>(v)) {}    // NOLINT
  Param(unsigned long v) : value_(static_cast<std::int64_t>(v)) {}       // NOLINT
  Param(unsigned long long v) : value_(static_cast<std::int64_t>(v)) {}  // NOLINT
  Param(bool v) : value_(v) {}                                   // NOLINT
  Param(double v) : value_(v) {}                                 // NOLINT
  Param(Byte v) : value_(v) {}                                   // NOLINT
  Param(Hex v) : value_(v) {}                                    // NOLINT
  Param(std::string v) : value_(std::move(v)) {}                 // NOLINT
  Param(std::string_view v) : value_(std::string(v)) {}          // NOLINT
  Param(const char* v) : value_(std::string(v)) {}               // NOLINT

  using Value = std::variant<std::int64_t, bool, double, Byte, Hex, std::string>;
  const Value& value() const { return value_; }

 private:
  Value value_;
};

// Encoders: one token each. Throw EncodeError as documented above.
std::string encode_int(std::int64_t value);
std::string encode_hex(std::uint32_t value);
std::string encode_bool(bool value);
/// Fixed notation with `digits` decimals (0…15), '.' whatever the locale.
std::string encode_double(double value, int digits = kDefaultDoubleDigits);
std::string encode_byte(std::uint8_t value);
std::string encode_string(std::string_view value);
std::string encode_param(const Param& param, int double_digits = kDefaultDoubleDigits);

/// The double a receiver decodes from encode_double(value, digits): what the
/// wire transmits of `value`. Idempotent.
double quantize_double(double value, int digits = kDefaultDoubleDigits);

// Decoders of one token (no surrounding blanks allowed). Never throw.
Decoded<std::int64_t> parse_int(std::string_view token);  ///< decimal, or 0x/0X hex
Decoded<bool> parse_bool(std::string_view token);          ///< 0 or 1
Decoded<double> parse_double(std::string_view token);      ///< decimal, optional exponent
Decoded<std::uint8_t> parse_byte(std::string_view token);  ///< 'HH'
Decoded<std::string> parse_string(std::string_view token); ///< "…" with escapes undone

}  // namespace tachy::geocom
