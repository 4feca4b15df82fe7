// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/plane_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>

namespace tachy::geometry {

Eigen::Vector4d Plane::homogeneous() const {
  return {normal.x(), normal.y(), normal.z(), offset_m()};
}

FitResult<PrincipalAxes> principal_axes(std::span<const Eigen::Vector3d> points,
                                        std::string_view caller) {
  if (points.empty()) return FitError{FitErrc::kEmptyInput, fmt::format("{}: no points", caller)};
  double max_abs_coordinate = 0.0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      return FitError{FitErrc::kNonFiniteInput,
                      fmt::format("{}: point {} has a non-finite coordinate", caller, i)};
    }
    max_abs_coordinate = std::max(max_abs_coordinate, points[i].cwiseAbs().maxCoeff());
  }
  const auto n = static_cast<Eigen::Index>(points.size());

  // Centroid (eqn. A.7) with one correction pass: the mean of the residual
  // offsets removes most of the summation's rounding, which matters when the
  // coordinates are 1e5 m and the extent is centimetres.
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& p : points) centroid += p;
  centroid /= static_cast<double>(n);
  Eigen::Vector3d correction = Eigen::Vector3d::Zero();
  for (const auto& p : points) correction += p - centroid;
  centroid += correction / static_cast<double>(n);

  // Centred (eqn. A.13) and normalised by the largest absolute entry (A.14).
  Eigen::Matrix<double, Eigen::Dynamic, 3> centred(n, 3);
  for (Eigen::Index i = 0; i < n; ++i) {
    centred.row(i) = (points[static_cast<std::size_t>(i)] - centroid).transpose();
  }
  const double k = centred.cwiseAbs().maxCoeff();
  // Spread below a few ulps of the coordinates is rounding, not geometry.
  const double rounding_m = 16.0 * std::numeric_limits<double>::epsilon() * max_abs_coordinate;
  if (k == 0.0 || k <= rounding_m) {
    return FitError{FitErrc::kCoincidentPoints,
                    fmt::format("{}: all {} points coincide (spread {:.3g} m)", caller, n, k)};
  }
  centred /= k;

  const Eigen::JacobiSVD<Eigen::Matrix<double, Eigen::Dynamic, 3>> svd(centred, Eigen::ComputeFullV);
  PrincipalAxes out;
  out.centroid = centroid;
  out.axes = svd.matrixV();
  if (out.axes.determinant() < 0.0) out.axes.col(2) = -out.axes.col(2);  // eqn. 3.7
  // Fewer than three points have fewer than three singular values; the
  // missing ones are zero (no spread along those axes).
  const auto& sigma = svd.singularValues();
  out.singular_values_m.setZero();
  out.singular_values_m.head(sigma.size()) = sigma * k;
  return out;
}

FitResult<PlaneFit> fit_plane(std::span<const Eigen::Vector3d> points, const PlaneFitOptions& options) {
  if (points.empty()) return FitError{FitErrc::kEmptyInput, "fit_plane: no points"};
  if (points.size() < 3) {
    return FitError{FitErrc::kTooFewPoints,
                    fmt::format("fit_plane: a plane needs at least 3 points, got {}", points.size())};
  }
  if (options.viewpoint && !options.viewpoint->allFinite()) {
    return FitError{FitErrc::kInvalidArgument, "fit_plane: viewpoint is not finite"};
  }
  auto axes = principal_axes(points, "fit_plane");
  if (!axes) return axes.error();
  const Eigen::Vector3d& s = axes->singular_values_m;
  if (s(1) <= kDegenerateSpreadRatio * s(0)) {
    return FitError{FitErrc::kCollinearPoints,
                    fmt::format("fit_plane: the {} points are collinear (spread {:.3g} m across a "
                                "{:.3g} m line), the plane normal is undefined",
                                points.size(), s(1), s(0))};
  }

  const Eigen::Vector3d b1 = axes->axes.col(0);
  Eigen::Vector3d normal = axes->axes.col(2);
  bool flip = false;
  if (options.viewpoint) {
    flip = normal.dot(*options.viewpoint - axes->centroid) < 0.0;
  } else {
    Eigen::Index largest = 0;
    normal.cwiseAbs().maxCoeff(&largest);
    flip = normal(largest) < 0.0;
  }
  if (flip) normal = -normal;

  PlaneFit fit;
  fit.plane.normal = normal;
  fit.plane.point = axes->centroid;
  fit.basis.col(0) = b1;
  fit.basis.col(1) = normal.cross(b1);
  fit.basis.col(2) = normal;
  fit.singular_values_m = s;
  fit.residuals_m.reserve(points.size());
  double sum_sq = 0.0;
  for (const auto& p : points) {
    const double r = fit.plane.signed_distance_m(p);
    fit.residuals_m.push_back(r);
    sum_sq += r * r;
    fit.max_abs_residual_m = std::max(fit.max_abs_residual_m, std::abs(r));
  }
  fit.rms_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return fit;
}

}  // namespace tachy::geometry
