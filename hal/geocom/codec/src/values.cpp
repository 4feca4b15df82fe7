// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/values.hpp"

#include <array>
#include <charconv>
#include <cmath>
#include <fmt/format.h>
#include <limits>
#include <system_error>

namespace tachy::geocom {
namespace {

constexpr char kHexDigits[] = "0123456789ABCDEF";

DecodeError wrong_type(std::string_view what, std::string_view token) {
  return DecodeError{DecodeErrorKind::wrong_type, fmt::format("'{}' is not {}", token, what)};
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

void check_digits(int digits) {
  if (digits < 0 || digits > kMaxDoubleDigits) {
    throw EncodeError(fmt::format("GeoCOM double precision must be 0…{} decimals, not {}", kMaxDoubleDigits,
                                  digits));
  }
}

}  // namespace

std::string encode_int(std::int64_t value) { return fmt::format("{}", value); }

std::string encode_hex(std::uint32_t value) { return fmt::format("0x{:X}", value); }

std::string encode_bool(bool value) { return value ? "1" : "0"; }

std::string encode_double(double value, int digits) {
  check_digits(digits);
  if (!std::isfinite(value)) throw EncodeError("GeoCOM cannot carry a non-finite double");
  if (std::fabs(value) >= kMaxEncodableMagnitude) {
    throw EncodeError(fmt::format("double {} is too large for a GeoCOM value (limit {})", value,
                                  kMaxEncodableMagnitude));
  }
  // to_chars: correctly rounded and independent of the C locale.
  std::array<char, 64> buffer{};
  const auto [end, ec] =
      std::to_chars(buffer.data(), buffer.data() + buffer.size(), value, std::chars_format::fixed, digits);
  if (ec != std::errc{}) throw EncodeError("double formatting failed");
  std::string text(buffer.data(), end);
  // A tiny negative value rounds to "-0.000…": send a plain zero.
  if (text.front() == '-' && text.find_first_not_of("-0.") == std::string::npos) text.erase(0, 1);
  return text;
}

std::string encode_byte(std::uint8_t value) {
  std::string text = "'";
  text += kHexDigits[value >> 4];
  text += kHexDigits[value & 0x0F];
  text += '\'';
  return text;
}

std::string encode_string(std::string_view value) {
  std::string text = "\"";
  for (const char c : value) {
    const auto byte = static_cast<std::uint8_t>(c);
    if (c == '\\' || c == '"' || c == '%' || c == '~') {
      text += '\\';
      text += c;
    } else if (byte < 0x20 || byte > 0x7E) {
      text += "\\x";
      text += kHexDigits[byte >> 4];
      text += kHexDigits[byte & 0x0F];
    } else {
      text += c;
    }
  }
  text += '"';
  return text;
}

std::string encode_param(const Param& param, int double_digits) {
  struct Visitor {
    int digits;
    std::string operator()(std::int64_t v) const { return encode_int(v); }
    std::string operator()(bool v) const { return encode_bool(v); }
    std::string operator()(double v) const { return encode_double(v, digits); }
    std::string operator()(Byte v) const { return encode_byte(v.value); }
    std::string operator()(Hex v) const { return encode_hex(v.value); }
    std::string operator()(const std::string& v) const { return encode_string(v); }
  };
  return std::visit(Visitor{double_digits}, param.value());
}

double quantize_double(double value, int digits) {
  const auto parsed = parse_double(encode_double(value, digits));
  return parsed.value();  // encode_double's output always parses
}

Decoded<std::int64_t> parse_int(std::string_view token) {
  if (token.empty()) return wrong_type("an integer", token);
  const bool hex = token.size() > 2 && token[0] == '0' && (token[1] == 'x' || token[1] == 'X');
  if (hex) {
    std::uint64_t value = 0;
    const auto digits = token.substr(2);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value, 16);
    if (ec == std::errc::result_out_of_range ||
        (ec == std::errc{} && value > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max()))) {
      return DecodeError{DecodeErrorKind::out_of_range, fmt::format("'{}' does not fit 64 bits", token)};
    }
    if (ec != std::errc{} || end != digits.data() + digits.size()) return wrong_type("a hex integer", token);
    return static_cast<std::int64_t>(value);
  }
  std::int64_t value = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value, 10);
  if (ec == std::errc::result_out_of_range) {
    return DecodeError{DecodeErrorKind::out_of_range, fmt::format("'{}' does not fit 64 bits", token)};
  }
  if (ec != std::errc{} || end != token.data() + token.size()) return wrong_type("an integer", token);
  return value;
}

Decoded<bool> parse_bool(std::string_view token) {
  if (token == "0") return false;
  if (token == "1") return true;
  return wrong_type("a boolean (0 or 1)", token);
}

Decoded<double> parse_double(std::string_view token) {
  // from_chars also reads "inf" and "nan"; GeoCOM never sends them, so a
  // token must start like a number.
  const std::size_t first = (!token.empty() && token[0] == '-') ? 1 : 0;
  if (token.size() <= first ||
      !(std::isdigit(static_cast<unsigned char>(token[first])) != 0 || token[first] == '.')) {
    return wrong_type("a number", token);
  }
  double value = 0.0;
  const auto [end, ec] =
      std::from_chars(token.data(), token.data() + token.size(), value, std::chars_format::general);
  if (ec == std::errc::result_out_of_range) {
    return DecodeError{DecodeErrorKind::out_of_range, fmt::format("'{}' is out of the double range", token)};
  }
  if (ec != std::errc{} || end != token.data() + token.size()) return wrong_type("a number", token);
  return value;
}

Decoded<std::uint8_t> parse_byte(std::string_view token) {
  if (token.size() != 4 || token[0] != '\'' || token[3] != '\'') return wrong_type("a byte ('HH')", token);
  const int high = hex_value(token[1]);
  const int low = hex_value(token[2]);
  if (high < 0 || low < 0) return wrong_type("a byte ('HH')", token);
  return static_cast<std::uint8_t>(high * 16 + low);
}

Decoded<std::string> parse_string(std::string_view token) {
  if (token.size() < 2 || token.front() != '"' || token.back() != '"') {
    return wrong_type("a string (\"…\")", token);
  }
  const auto body = token.substr(1, token.size() - 2);
  std::string out;
  out.reserve(body.size());
  for (std::size_t i = 0; i < body.size(); ++i) {
    const char c = body[i];
    const auto byte = static_cast<std::uint8_t>(c);
    if (c == '"') {
      return DecodeError{DecodeErrorKind::bad_token, fmt::format("unescaped '\"' inside string {}", token)};
    }
    if (byte < 0x20 || byte == 0x7F) {
      return DecodeError{DecodeErrorKind::bad_token,
                         fmt::format("raw control byte 0x{:02X} inside a string", byte)};
    }
    if (c != '\\') {
      out += c;
      continue;
    }
    if (i + 1 >= body.size()) {
      return DecodeError{DecodeErrorKind::bad_token, fmt::format("string {} ends inside an escape", token)};
    }
    const char e = body[++i];
    if (e == '\\' || e == '"' || e == '%' || e == '~') {
      out += e;
    } else if (e == 'x' && i + 2 < body.size() && hex_value(body[i + 1]) >= 0 && hex_value(body[i + 2]) >= 0) {
      out += static_cast<char>(hex_value(body[i + 1]) * 16 + hex_value(body[i + 2]));
      i += 2;
    } else {
      return DecodeError{DecodeErrorKind::bad_token,
                         fmt::format("bad escape '\\{}' in string {}", e, token)};
    }
  }
  return out;
}

}  // namespace tachy::geocom
