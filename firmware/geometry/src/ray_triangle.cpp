// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/ray_triangle.hpp"

#include <utility>

namespace tachy::geometry {

WatertightRay::WatertightRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction)
    : origin_(origin) {
  // The dominant axis becomes the ray axis, so the shear factors are ≤ 1 in
  // magnitude and the division below is by the largest component.
  const Eigen::Vector3d magnitude = direction.cwiseAbs();
  if (magnitude.x() >= magnitude.y()) {
    kz_ = magnitude.x() >= magnitude.z() ? 0 : 2;
  } else {
    kz_ = magnitude.y() >= magnitude.z() ? 1 : 2;
  }
  kx_ = (kz_ + 1) % 3;
  ky_ = (kx_ + 1) % 3;
  // A negative dominant component mirrors the frame; swapping x and y mirrors
  // it back, so the winding (and with it front/back) is preserved.
  if (direction[kz_] < 0.0) std::swap(kx_, ky_);
  shear_x_ = direction[kx_] / direction[kz_];
  shear_y_ = direction[ky_] / direction[kz_];
  shear_z_ = 1.0 / direction[kz_];
}

std::optional<TriangleHit> intersect_triangle(const Ray& ray, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  return WatertightRay(ray).intersect(a, b, c, ray.t_min_m, ray.t_max_m);
}

}  // namespace tachy::geometry
