// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/decoded.hpp"

#include <array>
#include <utility>

namespace tachy::geocom {
namespace {

constexpr std::array<std::pair<DecodeErrorKind, std::string_view>, 12> kNames{{
    {DecodeErrorKind::empty_line, "empty_line"},
    {DecodeErrorKind::line_too_long, "line_too_long"},
    {DecodeErrorKind::bad_prefix, "bad_prefix"},
    {DecodeErrorKind::bad_header, "bad_header"},
    {DecodeErrorKind::missing_colon, "missing_colon"},
    {DecodeErrorKind::missing_rc, "missing_rc"},
    {DecodeErrorKind::bad_checksum, "bad_checksum"},
    {DecodeErrorKind::bad_token, "bad_token"},
    {DecodeErrorKind::wrong_type, "wrong_type"},
    {DecodeErrorKind::out_of_range, "out_of_range"},
    {DecodeErrorKind::too_few_values, "too_few_values"},
    {DecodeErrorKind::missing_value, "missing_value"},
}};

}  // namespace

std::string_view to_string(DecodeErrorKind kind) {
  for (const auto& [value, name] : kNames) {
    if (value == kind) return name;
  }
  return "bad_token";
}

hal::Error to_hal_error(const DecodeError& error) {
  hal::Error out;
  out.code = hal::ErrorCode::decode_error;
  out.message = "GeoCOM reply not understood (" + std::string(to_string(error.kind)) + "): " + error.message;
  return out;
}

}  // namespace tachy::geocom
