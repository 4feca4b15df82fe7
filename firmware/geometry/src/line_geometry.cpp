// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/line_geometry.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <cmath>
#include <optional>

namespace tachy::geometry {
namespace {

std::optional<FitError> check_direction(const Eigen::Vector3d& point, const Eigen::Vector3d& direction,
                                        const char* what, const char* caller) {
  if (!point.allFinite() || !direction.allFinite()) {
    return FitError{FitErrc::kInvalidArgument, fmt::format("{}: {} is not finite", caller, what)};
  }
  if (direction.norm() == 0.0) {
    return FitError{FitErrc::kInvalidArgument, fmt::format("{}: {} has a zero direction", caller, what)};
  }
  return std::nullopt;
}

std::optional<FitError> check_tolerance(double tolerance_rad, const char* caller) {
  if (!(tolerance_rad >= 0.0 && tolerance_rad < 1.0)) {
    return FitError{FitErrc::kInvalidArgument,
                    fmt::format("{}: parallel tolerance {} rad is outside [0, 1)", caller, tolerance_rad)};
  }
  return std::nullopt;
}

// Closest points of two lines with unit directions, checked inputs.
LineClosestPoints closest_points_unit(const Eigen::Vector3d& q0, const Eigen::Vector3d& d0,
                                      const Eigen::Vector3d& q1, const Eigen::Vector3d& d1,
                                      double parallel_tolerance_rad) {
  LineClosestPoints out;
  const Eigen::Vector3d n = d0.cross(d1);
  const double sin_sq = n.squaredNorm();  // ac − b² of eqn. 3.18 for unit directions
  const Eigen::Vector3d w = q1 - q0;
  if (std::sqrt(sin_sq) <= std::sin(parallel_tolerance_rad)) {
    // Eqn. 3.20, parallel: s = 0, t = e/c with e = d₁ᵀ(q₀ − q₁), c = 1.
    out.constellation = LineConstellation::kParallel;
    out.s_m = 0.0;
    out.t_m = d1.dot(q0 - q1);
  } else {
    // Eqn. 3.18 rewritten with (be − cd) = ((q₁ − q₀) × d₁)·(d₀ × d₁) and
    // (ae − bd) = ((q₁ − q₀) × d₀)·(d₀ × d₁): accurate for small angles.
    out.constellation = LineConstellation::kSkew;
    out.s_m = w.cross(d1).dot(n) / sin_sq;
    out.t_m = w.cross(d0).dot(n) / sin_sq;
  }
  out.on_first = q0 + out.s_m * d0;  // eqn. 3.21
  out.on_second = q1 + out.t_m * d1;
  out.distance_m = (out.on_first - out.on_second).norm();
  return out;
}

}  // namespace

FitResult<LineClosestPoints> closest_points(const Line3& first, const Line3& second,
                                            double parallel_tolerance_rad) {
  constexpr const char* kCaller = "closest_points";
  if (auto e = check_direction(first.point, first.direction, "the first line", kCaller)) return *e;
  if (auto e = check_direction(second.point, second.direction, "the second line", kCaller)) return *e;
  if (auto e = check_tolerance(parallel_tolerance_rad, kCaller)) return *e;
  return closest_points_unit(first.point, first.direction.normalized(), second.point,
                             second.direction.normalized(), parallel_tolerance_rad);
}

FitResult<RayPlaneIntersection> intersect_ray_plane(const Ray& ray, const Plane& plane,
                                                    double parallel_tolerance_rad) {
  constexpr const char* kCaller = "intersect_ray_plane";
  if (auto e = check_direction(ray.origin, ray.direction, "the ray", kCaller)) return *e;
  if (auto e = check_direction(plane.point, plane.normal, "the plane", kCaller)) return *e;
  if (auto e = check_tolerance(parallel_tolerance_rad, kCaller)) return *e;
  const Eigen::Vector3d d = ray.direction.normalized();
  const Eigen::Vector3d n = plane.normal.normalized();

  RayPlaneIntersection out;
  out.origin_distance_m = n.dot(ray.origin - plane.point);
  out.cos_incidence = n.dot(d);
  if (std::abs(out.cos_incidence) <= std::sin(parallel_tolerance_rad)) {
    out.status = RayPlaneStatus::kParallel;
    out.point = ray.origin;
    out.distance_m = 0.0;
    return out;
  }
  // Eqn. 5.11 with nᵀC + d = nᵀ(C − x̄).
  out.distance_m = -out.origin_distance_m / out.cos_incidence;
  out.point = ray.origin + out.distance_m * d;  // eqn. 5.12
  out.status = out.distance_m >= 0.0 ? RayPlaneStatus::kHit : RayPlaneStatus::kBehindOrigin;
  return out;
}

FitResult<RayLineClosest> closest_point_on_line_to_ray(const Ray& ray, const Line3& line,
                                                       double parallel_tolerance_rad) {
  constexpr const char* kCaller = "closest_point_on_line_to_ray";
  if (auto e = check_direction(ray.origin, ray.direction, "the ray", kCaller)) return *e;
  if (auto e = check_direction(line.point, line.direction, "the line", kCaller)) return *e;
  if (auto e = check_tolerance(parallel_tolerance_rad, kCaller)) return *e;
  const Eigen::Vector3d d_ray = ray.direction.normalized();
  const Eigen::Vector3d d_line = line.direction.normalized();
  const LineClosestPoints lines =
      closest_points_unit(ray.origin, d_ray, line.point, d_line, parallel_tolerance_rad);

  RayLineClosest out;
  if (lines.constellation == LineConstellation::kParallel) {
    out.status = RayLineStatus::kParallel;
    out.ray_parameter_m = 0.0;
  } else if (lines.s_m < 0.0) {
    out.status = RayLineStatus::kBehindOrigin;
    out.ray_parameter_m = 0.0;
  } else {
    out.status = RayLineStatus::kClosest;
    out.ray_parameter_m = lines.s_m;
  }
  out.on_ray = ray.origin + out.ray_parameter_m * d_ray;
  // On the ray's origin the nearest line point is its foot; otherwise the
  // common perpendicular's foot computed above.
  out.line_parameter_m = out.status == RayLineStatus::kClosest ? lines.t_m : d_line.dot(ray.origin - line.point);
  out.on_line = line.point + out.line_parameter_m * d_line;
  out.distance_m = (out.on_line - out.on_ray).norm();
  return out;
}

double point_plane_distance_m(const Plane& plane, const Eigen::Vector3d& p) {
  return plane.signed_distance_m(p);
}

double point_line_distance_m(const Line3& line, const Eigen::Vector3d& p) { return line.distance_m(p); }

}  // namespace tachy::geometry
