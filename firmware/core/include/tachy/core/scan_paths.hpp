// SPDX-License-Identifier: Apache-2.0
// Scan paths: the instrument directions a scan job visits, in order.
#pragma once

#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include "tachy/core/pointing_cost.hpp"

namespace tachy::core {

/// Longest path a scan job accepts; bounds memory and job duration.
inline constexpr std::size_t kMaxScanPoints = 10000;

struct PathError {
  std::string field;    ///< the parameter at fault, e.g. "radius_rad"
  std::string message;  ///< why
};
using PathResult = std::variant<std::vector<Direction>, PathError>;

/// The circular corner scan of thesis eqn. 6.2: N points at
///   (Hz_i, V_i) = (Hz_0, V_0) + r·(cos ω_i, −sin ω_i),  ω_i = i·2π/(N + 1), i = 1…N,
/// a circle of radius r in angle space, measured in this order. Requires
/// 0 < r < π/4 so the circle stays on one face, 3 ≤ N ≤ kMaxScanPoints,
/// and every V_i inside (0, π).
PathResult circle_scan_path(const Direction& center, double radius_rad, std::size_t points);

/// A surface scan over Hz ∈ [hz_min, hz_max] × V ∈ [v_min, v_max] with the
/// given angular step, row by row (constant V) in serpentine order so the
/// telescope never flies back across the field. hz_max may be below hz_min
/// when the field crosses Hz = 0 (it then wraps through 2π). Both ends are
/// included when the span is a multiple of the step.
PathResult grid_scan_path(double hz_min_rad, double hz_max_rad, double v_min_rad, double v_max_rad,
                          double step_rad);

}  // namespace tachy::core
