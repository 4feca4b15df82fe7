// SPDX-License-Identifier: Apache-2.0
// Time as the instrument sees it. The HAL owns the clock: a real instrument
// runs on the steady clock, the simulator on a virtual one, and workflows
// report instrument time from it, apart from compute time.
#pragma once

#include <chrono>

namespace tachy::hal {

class Clock {
 public:
  using duration = std::chrono::nanoseconds;
  virtual ~Clock() = default;
  /// Monotonic time since an arbitrary epoch fixed for the clock's lifetime.
  virtual duration now() const = 0;
};

/// Wall-clock time from std::chrono::steady_clock, for real instruments.
class SteadyClock final : public Clock {
 public:
  duration now() const override;
};

}  // namespace tachy::hal
