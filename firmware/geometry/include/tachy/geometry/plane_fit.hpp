// SPDX-License-Identifier: Apache-2.0
// Least-squares plane through a point set by SVD of the centred, normalised
// coordinates (thesis eqns. A.12–A.14, A.8; the support-plane method of
// §5.1.4.2). Points may lie far from the origin (site coordinates, 1e5 m):
// everything is computed relative to the centroid, so the fit is as good there
// as at the origin.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

/// Relative threshold for degenerate point sets, shared by the plane, circle
/// and rigid fits: a set whose second principal spread is at most this
/// fraction of its first is treated as collinear. Rounding of coordinates at
/// 1e5 m over a 1 m extent gives ratios near 1e-11, real geometry far above.
inline constexpr double kDegenerateSpreadRatio = 1e-9;

/// Plane n·x + d = 0 with a unit normal (eqn. A.8), stored as normal and a
/// point on the plane so that distances far from the origin keep precision.
struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< unit length
  Eigen::Vector3d point = Eigen::Vector3d::Zero();    ///< on the plane (the centroid when fitted)

  /// d of eqn. A.8: −nᵀ·x̄, metres.
  double offset_m() const { return -normal.dot(point); }
  /// [n; d], the homogeneous plane vector p of eqns. A.8 and 5.9.
  Eigen::Vector4d homogeneous() const;
  /// Positive on the side the normal points to, metres.
  double signed_distance_m(const Eigen::Vector3d& p) const { return normal.dot(p - point); }
  /// Foot of the perpendicular from p.
  Eigen::Vector3d project(const Eigen::Vector3d& p) const { return p - signed_distance_m(p) * normal; }
};

/// Principal axes of a point set (eqns. A.12–A.14, 5.3–5.5): the SVD of the
/// centred coordinates divided by their largest absolute value k.
struct PrincipalAxes {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< eqn. A.7
  /// Columns: unit axes ordered by decreasing spread, right-handed
  /// (det = +1, the reflection-free basis of eqn. 3.7).
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  /// Singular values of the centred coordinate matrix, metres (k undone):
  /// sqrt(Σ of squared coordinates along each axis), descending.
  Eigen::Vector3d singular_values_m = Eigen::Vector3d::Zero();
};

/// Errors: empty, non-finite, coincident (all points within rounding of one
/// position, relative to the coordinates' magnitude). `caller` names the
/// operation in error messages.
FitResult<PrincipalAxes> principal_axes(std::span<const Eigen::Vector3d> points,
                                        std::string_view caller = "principal_axes");

struct PlaneFitOptions {
  /// If set, the normal is turned towards this point (e.g. the instrument
  /// origin, so the normal faces the station). Otherwise its largest
  /// component is made positive, so the sign is deterministic.
  std::optional<Eigen::Vector3d> viewpoint;
};

struct PlaneFit {
  Plane plane;
  /// Right-handed [b₁ b₂ n] of eqn. 3.7: b₁ the direction of largest spread,
  /// b₃ = plane.normal.
  Eigen::Matrix3d basis = Eigen::Matrix3d::Identity();
  std::vector<double> residuals_m;  ///< signed distance of each point, input order
  double rms_m = 0.0;               ///< RMS of residuals_m
  double max_abs_residual_m = 0.0;
  Eigen::Vector3d singular_values_m = Eigen::Vector3d::Zero();  ///< as PrincipalAxes
};

/// Errors: empty, fewer than 3 points, non-finite, coincident, collinear
/// (second spread ≤ kDegenerateSpreadRatio × first: the normal is undefined).
FitResult<PlaneFit> fit_plane(std::span<const Eigen::Vector3d> points,
                              const PlaneFitOptions& options = {});

}  // namespace tachy::geometry
