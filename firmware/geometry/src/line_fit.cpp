// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/line_fit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tachy/geometry/plane_fit.hpp"

namespace tachy::geometry {

FitResult<LineFit> fit_line(std::span<const Eigen::Vector3d> points) {
  if (points.empty()) return FitError{FitErrc::kEmptyInput, "fit_line: no points"};
  if (points.size() < 2) {
    return FitError{FitErrc::kTooFewPoints, "fit_line: a line needs at least 2 points, got 1"};
  }
  auto axes = principal_axes(points, "fit_line");
  if (!axes) return axes.error();
  Eigen::Vector3d direction = axes->axes.col(0);
  // The SVD leaves the sign open; the point order fixes it, so a line
  // measured left to right points left to right.
  if (direction.dot(points.back() - points.front()) < 0.0) direction = -direction;

  LineFit fit;
  fit.line.point = axes->centroid;
  fit.line.direction = direction;
  fit.singular_values_m = axes->singular_values_m;
  fit.residuals_m.reserve(points.size());
  double sum_sq = 0.0;
  for (const auto& p : points) {
    const double r = fit.line.distance_m(p);
    fit.residuals_m.push_back(r);
    sum_sq += r * r;
    fit.max_residual_m = std::max(fit.max_residual_m, r);
  }
  fit.rms_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return fit;
}

}  // namespace tachy::geometry
