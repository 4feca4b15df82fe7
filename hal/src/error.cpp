// SPDX-License-Identifier: Apache-2.0
#include "tachy/hal/error.hpp"

namespace tachy::hal {

std::string_view to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::no_target: return "no_target";
    case ErrorCode::timeout: return "instrument_timeout";
    case ErrorCode::motor_error: return "motor_error";
    case ErrorCode::not_supported: return "not_supported";
    case ErrorCode::link_down: return "link_down";
    case ErrorCode::cancelled: return "cancelled";
    case ErrorCode::busy: return "busy";
    case ErrorCode::out_of_range: return "out_of_range";
    case ErrorCode::decode_error: return "decode_error";
    case ErrorCode::instrument_fault: return "instrument_fault";
  }
  return "instrument_fault";
}

}  // namespace tachy::hal
