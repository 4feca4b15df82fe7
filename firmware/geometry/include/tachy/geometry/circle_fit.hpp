// SPDX-License-Identifier: Apache-2.0
// Circle through 3D points (thesis §3.1.3–3.1.4): fit the plane (eqn. 3.7),
// project into it (3.8), solve the algebraic circle (3.9–3.12) in normalised
// in-plane coordinates, optionally refine it to the geometric least-squares
// circle, lift the centre back to 3D (3.13) and fix the normal's sign (3.14).
// This is how a joint's rotation axis is recovered from points measured while
// the joint turns.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

struct Circle3 {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit; the rotation axis direction
  double radius_m = 0.0;
};

/// How the normal's sign is chosen (the plane fit alone leaves it open).
enum class CircleOrientation {
  /// Eqn. 3.14 generalised to all consecutive pairs: the normal is chosen so
  /// the points, in input order, turn counter-clockwise (right-handed) about
  /// it, i.e. positive rotation for increasing control angle. Consecutive
  /// points must be less than π apart on the circle (thesis footnote 5).
  kPointOrder,
  /// The normal is chosen with a positive component along `reference`.
  kReference,
};

struct CircleFitOptions {
  CircleOrientation orientation = CircleOrientation::kPointOrder;
  Eigen::Vector3d reference = Eigen::Vector3d::UnitZ();  ///< used by kReference only
  /// Refine the algebraic circle (eqn. 3.12, biased on short noisy arcs) by
  /// Gauss–Newton on the geometric distances. Kept only if it lowers them.
  bool geometric_refinement = true;
};

struct CircleFit {
  Circle3 circle;
  /// Per point, input order: distance to the circle in 3D (≥ 0),
  /// sqrt(radial² + out_of_plane²).
  std::vector<double> residuals_m;
  std::vector<double> radial_residuals_m;        ///< in-plane distance to the centre − radius
  std::vector<double> out_of_plane_residuals_m;  ///< signed distance from the circle's plane
  double rms_m = 0.0;                            ///< RMS of residuals_m
  double max_residual_m = 0.0;
};

/// Errors: empty, fewer than 3 points, non-finite, coincident, collinear,
/// kInvalidArgument for a zero or non-finite reference, kAmbiguousOrientation
/// when the point order (or the reference, perpendicular to the normal) does
/// not decide the normal's sign.
FitResult<CircleFit> fit_circle(std::span<const Eigen::Vector3d> points,
                                const CircleFitOptions& options = {});

}  // namespace tachy::geometry
