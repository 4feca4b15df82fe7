// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/backoff.hpp"

#include <algorithm>

namespace tachy::geocom {

std::chrono::milliseconds backoff_delay(const BackoffPolicy& policy, unsigned failures) {
  const auto initial = std::max(policy.initial, std::chrono::milliseconds(1));
  const auto maximum = std::max(policy.maximum, initial);
  auto delay = initial;
  // Doubling stops at the cap, so no shift or multiplication can overflow.
  for (unsigned i = 0; i < failures && delay < maximum; ++i) delay = std::min(delay * 2, maximum);
  return delay;
}

}  // namespace tachy::geocom
