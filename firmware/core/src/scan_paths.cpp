// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/scan_paths.hpp"

#include <cmath>

#include "tachy/geometry/angles.hpp"

namespace tachy::core {

using geometry::kPi;
using geometry::kTwoPi;

PathResult circle_scan_path(const Direction& center, double radius_rad, std::size_t points) {
  if (!std::isfinite(radius_rad) || radius_rad <= 0.0 || radius_rad >= kPi / 4) {
    return PathError{"radius_rad", "must be in (0, π/4) rad"};
  }
  if (points < 3 || points > kMaxScanPoints) {
    return PathError{"points", "must be between 3 and " + std::to_string(kMaxScanPoints)};
  }
  if (center.v_rad - radius_rad <= 0.0 || center.v_rad + radius_rad >= kPi) {
    return PathError{"center_v", "the circle would cross the zenith or the nadir"};
  }
  std::vector<Direction> path;
  path.reserve(points);
  const double step = kTwoPi / static_cast<double>(points + 1);
  for (std::size_t i = 1; i <= points; ++i) {
    const double omega = static_cast<double>(i) * step;
    path.push_back({geometry::wrap_two_pi(center.hz_rad + radius_rad * std::cos(omega)),
                    center.v_rad - radius_rad * std::sin(omega)});
  }
  return path;
}

PathResult grid_scan_path(double hz_min_rad, double hz_max_rad, double v_min_rad, double v_max_rad,
                          double step_rad) {
  for (const auto& [name, value] : {std::pair{"hz_min", hz_min_rad}, std::pair{"hz_max", hz_max_rad},
                                    std::pair{"v_min", v_min_rad}, std::pair{"v_max", v_max_rad}}) {
    if (!std::isfinite(value)) return PathError{name, "must be a finite angle"};
  }
  if (!std::isfinite(step_rad) || step_rad <= 0.0) return PathError{"step_rad", "must be positive"};
  if (v_min_rad <= 0.0 || v_max_rad >= kPi || v_min_rad > v_max_rad) {
    return PathError{"v_min", "need 0 < v_min ≤ v_max < π"};
  }
  const double hz_span = geometry::wrap_two_pi(hz_max_rad - hz_min_rad);
  // A tolerance of a millionth of a step keeps the end of an exact multiple.
  const auto count = [step_rad](double span) {
    return static_cast<std::size_t>(std::floor(span / step_rad + 1e-6)) + 1;
  };
  const double columns_f = std::floor(hz_span / step_rad + 1e-6) + 1;
  const double rows_f = std::floor((v_max_rad - v_min_rad) / step_rad + 1e-6) + 1;
  if (columns_f * rows_f > static_cast<double>(kMaxScanPoints)) {
    return PathError{"step_rad", "the grid would have more than " + std::to_string(kMaxScanPoints) + " points"};
  }
  const std::size_t columns = count(hz_span);
  const std::size_t rows = count(v_max_rad - v_min_rad);
  std::vector<Direction> path;
  path.reserve(columns * rows);
  for (std::size_t row = 0; row < rows; ++row) {
    const double v = v_min_rad + static_cast<double>(row) * step_rad;
    for (std::size_t k = 0; k < columns; ++k) {
      const std::size_t column = (row % 2 == 0) ? k : columns - 1 - k;
      path.push_back({geometry::wrap_two_pi(hz_min_rad + static_cast<double>(column) * step_rad), v});
    }
  }
  return path;
}

}  // namespace tachy::core
