// SPDX-License-Identifier: Apache-2.0
// An independent yardstick for solve_tsp (tsp.hpp), used by its tests, its
// benchmark and `tachy-lab bench`: plain first-improvement 2-opt on the open
// path from random orders, nothing shared with the solver but the cost matrix.
#pragma once

#include <cstdint>

#include "tachy/core/tsp.hpp"

namespace tachy::core {

/// Best final cost of `restarts` runs of first-improvement 2-opt on the open
/// path, each from a random order (std::mt19937_64 seeded with `seed`, so the
/// result repeats). Gains use the symmetric four-edge formula, so this is only
/// meaningful on (numerically) symmetric costs. restarts ≥ 1; throws like
/// tsp_path_cost for an empty problem.
double best_random_restart_two_opt(const TspCostMatrix& costs, int restarts, std::uint64_t seed);

}  // namespace tachy::core
