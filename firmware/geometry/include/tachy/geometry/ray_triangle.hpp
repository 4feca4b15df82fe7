// SPDX-License-Identifier: Apache-2.0
// Watertight ray–triangle intersection after Woop, Benthin & Wald,
// "Watertight Ray/Triangle Intersection", JCGT 2(1), 2013, in double precision.
//
// The ray is mapped to the +z axis by a per-ray permutation and shear; each
// triangle is then tested in 2-D with three edge functions U, V, W. A vertex
// shared by two triangles is transformed by the same arithmetic in both, and
// the edge function of a shared edge is computed from the same two rounded
// products in both (only negated), so the two triangles always agree which
// side of their common edge the ray passes: no ray slips through a shared
// edge or vertex of a connected mesh, and a ray exactly on an edge hits both.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "tachy/geometry/ray.hpp"

namespace tachy::geometry {

/// Result of one ray–triangle test.
struct TriangleHit {
  double t_m = 0.0;  ///< distance along the (unit-direction) ray, metres
  /// Weights of the vertices a, b, c: hit point = w0·a + w1·b + w2·c, each in
  /// [0, 1], summing to 1 up to rounding.
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  /// True when the ray arrives on the front side, i.e. against the normal
  /// (b − a) × (c − a) of a counter-clockwise triangle (TriangleMesh convention).
  bool front_facing = false;
};

namespace detail {

/// coordinate − slope·along, rounded the same way on every call. Where the
/// target has a fused multiply-add the compiler may contract the expression in
/// one place and not another; an explicit fma fixes one rounding everywhere.
inline double shear(double coordinate, double slope, double along) {
#ifdef __FP_FAST_FMA
  return std::fma(-slope, along, coordinate);
#else
  return coordinate - slope * along;
#endif
}

/// The 2-D edge function qx·py − qy·px of the directed edge p → q seen from the
/// origin (Woop et al. U, V, W). Swapping p and q swaps the two products, so
/// the result is exactly negated and neighbours agree on its sign.
///
/// When the rounded products tie (the computed U, V or W would be exactly 0),
/// the paper re-evaluates at higher precision. In double the next precision is
/// exact: fma yields each product's rounding error exactly, and the sign of
/// the true difference is the sign of the difference of those errors.
inline double edge_function(double px, double py, double qx, double qy) {
  const double lhs = qx * py;
  const double rhs = qy * px;
  if (lhs != rhs) return lhs - rhs;
  return std::fma(qx, py, -lhs) - std::fma(qy, px, -rhs);
}

}  // namespace detail

/// The per-ray part of the watertight test, computed once and reused for
/// every triangle the ray is tested against. Any frame; the triangles must be
/// given in the same frame as the origin.
class WatertightRay {
 public:
  /// direction: finite and non-zero; t is measured in units of its length
  /// (metres for a unit direction, as Ray guarantees).
  WatertightRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction);
  explicit WatertightRay(const Ray& ray) : WatertightRay(ray.origin, ray.direction) {}

  /// Hit of the triangle (a, b, c) with t ∈ [t_min_m, t_max_m], either side
  /// facing; nothing for a miss, an edge-on or degenerate triangle, or a hit
  /// outside the range.
  std::optional<TriangleHit> intersect(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                       const Eigen::Vector3d& c, double t_min_m,
                                       double t_max_m) const;

 private:
  Eigen::Vector3d origin_;
  int kx_ = 0;  ///< axis mapped to sheared x
  int ky_ = 1;  ///< axis mapped to sheared y
  int kz_ = 2;  ///< dominant axis of the direction, mapped to the ray axis
  double shear_x_ = 0.0;
  double shear_y_ = 0.0;
  double shear_z_ = 1.0;
};

/// One-off test of a ray against one triangle over the ray's own t range.
std::optional<TriangleHit> intersect_triangle(const Ray& ray, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c);

// Defined here so that the BVH's leaf loop can inline it.
inline std::optional<TriangleHit> WatertightRay::intersect(const Eigen::Vector3d& a,
                                                           const Eigen::Vector3d& b,
                                                           const Eigen::Vector3d& c,
                                                           double t_min_m,
                                                           double t_max_m) const {
  const Eigen::Vector3d pa = a - origin_;
  const Eigen::Vector3d pb = b - origin_;
  const Eigen::Vector3d pc = c - origin_;
  // Vertices in the sheared frame in which the ray is the +z axis.
  const double ax = detail::shear(pa[kx_], shear_x_, pa[kz_]);
  const double ay = detail::shear(pa[ky_], shear_y_, pa[kz_]);
  const double bx = detail::shear(pb[kx_], shear_x_, pb[kz_]);
  const double by = detail::shear(pb[ky_], shear_y_, pb[kz_]);
  const double cx = detail::shear(pc[kx_], shear_x_, pc[kz_]);
  const double cy = detail::shear(pc[ky_], shear_y_, pc[kz_]);

  // U weighs a (edge b → c), V weighs b (edge c → a), W weighs c (edge a → b).
  const double u = detail::edge_function(bx, by, cx, cy);
  const double v = detail::edge_function(cx, cy, ax, ay);
  // Inside means all three on the same side; zeros (on an edge) count as both.
  // Most misses are decided by the first two already.
  if ((u < 0.0 && v > 0.0) || (u > 0.0 && v < 0.0)) return std::nullopt;
  const double w = detail::edge_function(ax, ay, bx, by);
  if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) return std::nullopt;
  const double det = u + v + w;
  if (det == 0.0) return std::nullopt;  // edge-on or degenerate

  // Sheared z of the vertices is their distance along the ray; interpolate it.
  const double t_scaled = u * (shear_z_ * pa[kz_]) + v * (shear_z_ * pb[kz_]) +
                          w * (shear_z_ * pc[kz_]);
  const double inv_det = 1.0 / det;
  const double t_m = t_scaled * inv_det;
  if (!(t_m >= t_min_m && t_m <= t_max_m)) return std::nullopt;  // also rejects NaN
  // det is −(normal's sheared z); the shear keeps orientation and maps the ray
  // direction to +z, so det > 0 means the direction opposes the normal.
  return TriangleHit{t_m, Eigen::Vector3d(u * inv_det, v * inv_det, w * inv_det), det > 0.0};
}

}  // namespace tachy::geometry
