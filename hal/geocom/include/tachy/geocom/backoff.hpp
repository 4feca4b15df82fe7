// SPDX-License-Identifier: Apache-2.0
// Reconnect backoff: the delay before reconnect attempt n doubles from
// `initial` up to `maximum`, so a missing instrument costs little while a
// briefly dropped one is back quickly. Pure.
#pragma once

#include <chrono>

namespace tachy::geocom {

struct BackoffPolicy {
  std::chrono::milliseconds initial{250};
  std::chrono::milliseconds maximum{5000};
};

/// Delay before attempt `failures` (0 = after the first failure): initial·2^failures, capped.
std::chrono::milliseconds backoff_delay(const BackoffPolicy& policy, unsigned failures);

}  // namespace tachy::geocom
