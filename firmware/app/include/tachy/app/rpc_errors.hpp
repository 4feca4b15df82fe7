// SPDX-License-Identifier: Apache-2.0
// How instrument errors appear on the wire.
#pragma once

#include "tachy/hal/error.hpp"
#include "tachy/protocol/json_rpc.hpp"

namespace tachy::app {

/// The application error for a HAL error; data carries the stable code and,
/// when the instrument reported one, its own code as {"grc", "grc_name"}.
protocol::RpcFailure failure_from(const hal::Error& error);

protocol::AppError app_error_from(hal::ErrorCode code);

}  // namespace tachy::app
