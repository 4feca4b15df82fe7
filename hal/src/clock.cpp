// SPDX-License-Identifier: Apache-2.0
#include "tachy/hal/clock.hpp"

namespace tachy::hal {

SteadyClock::duration SteadyClock::now() const {
  return std::chrono::duration_cast<duration>(std::chrono::steady_clock::now().time_since_epoch());
}

}  // namespace tachy::hal
