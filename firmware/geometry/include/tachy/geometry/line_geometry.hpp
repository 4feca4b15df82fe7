// SPDX-License-Identifier: Apache-2.0
// Incidence queries between lines, rays and planes: closest points of two 3D
// lines (thesis eqns. 3.15–3.21, joint axes in §3.1.5), ray–plane intersection
// (eqns. 5.11–5.12, the support-plane corner), the point on a line closest to a
// view ray (the support-line corner, §5.1.3.3) and point–plane distance.
//
// Geometric special cases (parallel, behind the ray origin) are statuses of a
// valid answer; only malformed input (zero or non-finite directions) is a
// FitError. Directions need not be unit length; they are normalised inside.
#pragma once

#include <Eigen/Core>

#include "tachy/geometry/fit_result.hpp"
#include "tachy/geometry/line_fit.hpp"
#include "tachy/geometry/plane_fit.hpp"
#include "tachy/geometry/ray.hpp"

namespace tachy::geometry {

// Rays are geometry::Ray (ray.hpp): R(l) = origin + l·direction, l ≥ 0
// (eqn. A.9); the functions here ignore its t range.

/// Two directions closer than this angle are parallel. Near it the foot
/// points of the common perpendicular are barely determined by double
/// precision input: rounding moves them by ~ε·|q₀ − q₁|/θ + gap·ε/θ².
inline constexpr double kParallelToleranceRad = 1e-10;

/// Spatial constellation c_c of eqn. 3.20; intersecting lines are the skew
/// case with zero distance, as in the thesis.
enum class LineConstellation { kSkew, kParallel };

struct LineClosestPoints {
  LineConstellation constellation = LineConstellation::kSkew;
  double s_m = 0.0;  ///< parameter on the first line (s_c, metres along the unit direction)
  double t_m = 0.0;  ///< parameter on the second line (t_c)
  Eigen::Vector3d on_first = Eigen::Vector3d::Zero();   ///< q_s (eqn. 3.21)
  Eigen::Vector3d on_second = Eigen::Vector3d::Zero();  ///< q_t
  double distance_m = 0.0;                              ///< ‖q_s − q_t‖
};

/// Eqns. 3.18–3.21, with s and t from cross products rather than the divisor
/// ac − b² (which cancels catastrophically for near-parallel lines). Parallel
/// lines: s = 0 and q_t is the foot of q₀ on the second line (eqn. 3.20).
/// Errors: kInvalidArgument for a zero or non-finite direction or point.
FitResult<LineClosestPoints> closest_points(const Line3& first, const Line3& second,
                                            double parallel_tolerance_rad = kParallelToleranceRad);

enum class RayPlaneStatus {
  kHit,           ///< intersection at l ≥ 0
  kBehindOrigin,  ///< the ray's line meets the plane at l < 0; `point` is that meeting point
  kParallel,      ///< ray parallel to the plane (or in it): no single intersection
};

struct RayPlaneIntersection {
  RayPlaneStatus status = RayPlaneStatus::kHit;
  /// x_target of eqn. 5.12 (kHit, kBehindOrigin); the ray origin for kParallel.
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  double distance_m = 0.0;  ///< ray parameter t of eqn. 5.11 (0 for kParallel)
  /// Signed distance of the ray origin from the plane; for kParallel it tells
  /// a ray beside the plane from one lying in it.
  double origin_distance_m = 0.0;
  double cos_incidence = 0.0;  ///< n·d of the unit vectors: the denominator of eqn. 5.11
};

/// Eqns. 5.11–5.12, evaluated relative to plane.point. Parallel when the ray
/// is within parallel_tolerance_rad of the plane.
/// Errors: kInvalidArgument for a zero or non-finite direction/normal/point.
FitResult<RayPlaneIntersection> intersect_ray_plane(const Ray& ray, const Plane& plane,
                                                    double parallel_tolerance_rad = kParallelToleranceRad);

enum class RayLineStatus {
  kClosest,       ///< the closest approach lies on the ray (l ≥ 0)
  kBehindOrigin,  ///< it lies behind the origin; the ray's closest point is its origin
  kParallel,      ///< no unique closest point; the origin's foot on the line is given
};

struct RayLineClosest {
  RayLineStatus status = RayLineStatus::kClosest;
  Eigen::Vector3d on_line = Eigen::Vector3d::Zero();  ///< the answer: the line point nearest the ray
  Eigen::Vector3d on_ray = Eigen::Vector3d::Zero();
  double ray_parameter_m = 0.0;   ///< l of on_ray, ≥ 0
  double line_parameter_m = 0.0;  ///< t of on_line
  double distance_m = 0.0;        ///< ‖on_line − on_ray‖, the miss distance
};

/// The point on `line` closest to `ray` (support-line corner: the view ray
/// through the corner pixel against the fitted edge line).
/// Errors: kInvalidArgument as for closest_points.
FitResult<RayLineClosest> closest_point_on_line_to_ray(const Ray& ray, const Line3& line,
                                                       double parallel_tolerance_rad = kParallelToleranceRad);

/// Signed distance of p from the plane, positive on the normal's side, metres.
double point_plane_distance_m(const Plane& plane, const Eigen::Vector3d& p);

/// Perpendicular distance of p from the line, metres.
double point_line_distance_m(const Line3& line, const Eigen::Vector3d& p);

}  // namespace tachy::geometry
