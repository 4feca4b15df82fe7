// SPDX-License-Identifier: Apache-2.0
// Least-squares 3D line through a point set (thesis eqns. 5.3–5.7, the
// support-line method of §5.1.3.2): centroid, then the direction of largest
// spread of the centred, normalised points by SVD.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

/// Line L(t) = point + t·direction (eqn. 5.7); t is in metres because the
/// direction has unit length.
struct Line3 {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::UnitX();  ///< unit length

  Eigen::Vector3d at(double t_m) const { return point + t_m * direction; }
  /// Parameter of the foot of the perpendicular from p, metres.
  double parameter_m(const Eigen::Vector3d& p) const { return direction.dot(p - point); }
  Eigen::Vector3d project(const Eigen::Vector3d& p) const { return at(parameter_m(p)); }
  /// Perpendicular distance of p, metres (≥ 0).
  double distance_m(const Eigen::Vector3d& p) const { return (p - project(p)).norm(); }
};

struct LineFit {
  Line3 line;  ///< point = centroid; direction points from the first input towards the last
  std::vector<double> residuals_m;  ///< perpendicular distance of each point (≥ 0), input order
  double rms_m = 0.0;
  double max_residual_m = 0.0;
  /// Singular values of the centred coordinates, metres, descending: [0] is
  /// the spread along the line, [1] and [2] across it.
  Eigen::Vector3d singular_values_m = Eigen::Vector3d::Zero();
};

/// Two points give the line through them (eqn. 5.7 directly); more give the
/// least-squares line. Errors: empty, fewer than 2 points, non-finite,
/// coincident (no direction).
FitResult<LineFit> fit_line(std::span<const Eigen::Vector3d> points);

}  // namespace tachy::geometry
