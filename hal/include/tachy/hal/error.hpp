// SPDX-License-Identifier: Apache-2.0
// Typed instrument errors. Every HAL operation ends in a value or one of these;
// the stable string of each code is what the protocol puts in error.data.code.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace tachy::hal {

enum class ErrorCode {
  no_target,      ///< the EDM got no usable return (open sky, too dark, out of range)
  timeout,        ///< the instrument did not answer within the operation's deadline
  motor_error,    ///< the servo could not reach or hold the commanded position
  not_supported,  ///< the instrument lacks the capability or the call
  link_down,      ///< the byte link to the instrument is gone
  cancelled,      ///< stopped by stop() or by the caller
  busy,           ///< the instrument is executing another operation
  out_of_range,   ///< an argument is outside what the instrument accepts
  decode_error,   ///< a reply could not be understood
  instrument_fault,  ///< any other failure the instrument reported
};

/// Stable identifier, e.g. "no_target"; never changes once published.
std::string_view to_string(ErrorCode code);

/// The instrument's own return code, when it reported one (e.g. GeoCOM GRC).
struct InstrumentCode {
  int value = 0;
  std::string name;  ///< e.g. "TMC_DIST_ERROR"; empty when unknown
};

struct Error {
  ErrorCode code = ErrorCode::instrument_fault;
  std::string message;  ///< for people: what failed and why
  std::optional<InstrumentCode> instrument_code;
};

}  // namespace tachy::hal
