// SPDX-License-Identifier: Apache-2.0
// The scan.* jobs: measure a fixed path of directions in order.
#pragma once

#include <vector>

#include <nlohmann/json.hpp>

#include "tachy/app/job_context.hpp"
#include "tachy/core/pointing_cost.hpp"
#include "tachy/hal/types.hpp"

namespace tachy::app {

/// A scan: the directions to visit in order, and how to shoot at each.
struct ScanPlan {
  std::vector<core::Direction> path;
  hal::EdmMode mode = hal::EdmMode::standard;
  nlohmann::json extra_result = nlohmann::json::object();  ///< merged into job.result
};

/// Moves to each direction and shoots. A miss (no_target into open sky,
/// out_of_range) is part of the result, not its end; the result is
/// extra_result plus {points, planned} (partial when the job ended early).
JobBody scan_job_body(ScanPlan plan);

}  // namespace tachy::app
