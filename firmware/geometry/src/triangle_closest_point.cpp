// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/triangle_closest_point.hpp"

#include <algorithm>
#include <optional>

namespace tachy::geometry {
namespace {

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return a;
  const double s = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + s * ab;
}

}  // namespace

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson 5.1.5: find the Voronoi region of p (vertex, edge or face) with
  // dot products only, then project onto that feature.
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }

  // Face region: va, vb, vc are proportional to the barycentrics; their sum
  // is |ab × ac|². For a sliver triangle the sum is tiny against |ab|²·|ac|²,
  // the barycentrics lose their precision and the projection can land far
  // outside the triangle, so there the nearest of the face projection (when it
  // is inside) and the three edges is taken.
  const double sum = va + vb + vc;
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  std::optional<Eigen::Vector3d> face;
  if (sum > 0.0) {
    const double v = vb / sum;
    const double w = vc / sum;
    if (v >= 0.0 && w >= 0.0 && v + w <= 1.0) face = a + v * ab + w * ac;
  }
  if (face && sum > 1e-6 * scale) return *face;
  const Eigen::Vector3d candidates[4] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                         closest_point_on_segment(p, c, a), face.value_or(a)};
  const Eigen::Vector3d* best = &candidates[0];
  for (const auto& q : candidates) {
    if ((q - p).squaredNorm() < (*best - p).squaredNorm()) best = &q;
  }
  return *best;
}

}  // namespace tachy::geometry
