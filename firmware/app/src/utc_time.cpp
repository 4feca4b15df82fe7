// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/utc_time.hpp"

#include <chrono>
#include <fmt/chrono.h>

namespace tachy::app {

std::string utc_now_iso8601() {
  // fmt 9 prints time points to the second only, so the milliseconds are added by hand.
  const auto now = std::chrono::time_point_cast<std::chrono::milliseconds>(std::chrono::system_clock::now());
  const auto seconds = std::chrono::time_point_cast<std::chrono::seconds>(now);
  const auto millis = (now - seconds).count();
  return fmt::format("{:%Y-%m-%dT%H:%M:%S}.{:03d}Z", seconds, millis);
}

}  // namespace tachy::app
