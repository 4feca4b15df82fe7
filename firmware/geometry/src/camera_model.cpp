// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/camera_model.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace tachy::geometry {

CameraModel::CameraModel(const CameraIntrinsics& intrinsics) : intrinsics_(intrinsics) {
  const auto& k = intrinsics_;
  if (!(std::isfinite(k.fx_px) && k.fx_px > 0.0 && std::isfinite(k.fy_px) && k.fy_px > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "CameraModel: focal lengths must be finite and > 0 (fx = {} px, fy = {} px)", k.fx_px, k.fy_px));
  }
  if (!std::isfinite(k.cx_px) || !std::isfinite(k.cy_px)) {
    throw std::invalid_argument(
        fmt::format("CameraModel: principal point ({}, {}) px is not finite", k.cx_px, k.cy_px));
  }
  if (k.width_px <= 0 || k.height_px <= 0) {
    throw std::invalid_argument(
        fmt::format("CameraModel: image size {} x {} px must be positive", k.width_px, k.height_px));
  }
}

Eigen::Matrix3d CameraModel::K() const {
  Eigen::Matrix3d K;
  K << intrinsics_.fx_px, 0.0, intrinsics_.cx_px,  //
      0.0, intrinsics_.fy_px, intrinsics_.cy_px,   //
      0.0, 0.0, 1.0;
  return K;
}

bool CameraModel::contains(const Eigen::Vector2d& pixel_px) const {
  return pixel_px.x() >= -0.5 && pixel_px.x() < intrinsics_.width_px - 0.5 && pixel_px.y() >= -0.5 &&
         pixel_px.y() < intrinsics_.height_px - 0.5;
}

std::optional<PixelProjection> CameraModel::project(const Eigen::Vector3d& p_cam) const {
  // Written as ratios instead of K·p followed by a division so that a point
  // on the optical axis lands exactly on the principal point.
  if (!(p_cam.z() > 0.0)) return std::nullopt;
  PixelProjection out;
  out.pixel_px = {intrinsics_.fx_px * (p_cam.x() / p_cam.z()) + intrinsics_.cx_px,
                  intrinsics_.fy_px * (p_cam.y() / p_cam.z()) + intrinsics_.cy_px};
  if (!out.pixel_px.allFinite()) return std::nullopt;  // z so small the ratio overflowed
  out.depth_m = p_cam.z();
  out.inside_image = contains(out.pixel_px);
  return out;
}

Eigen::Vector3d CameraModel::ray_direction_cam(const Eigen::Vector2d& pixel_px) const {
  const Eigen::Vector3d k_inv_u((pixel_px.x() - intrinsics_.cx_px) / intrinsics_.fx_px,
                                (pixel_px.y() - intrinsics_.cy_px) / intrinsics_.fy_px, 1.0);
  return k_inv_u.normalized();
}

std::optional<PixelProjection> project_point(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                                             const Eigen::Vector3d& p_base) {
  // T⁻¹ via Rᵀ(p − t): the difference first keeps precision for site
  // coordinates far from the origin.
  const Eigen::Vector3d p_cam = T_base_cam.linear().transpose() * (p_base - T_base_cam.translation());
  return camera.project(p_cam);
}

Ray back_project(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                 const Eigen::Vector2d& pixel_px) {
  // Built directly rather than through make_ray: the direction is a rotated
  // unit vector, finite for any finite pixel.
  Ray ray;
  ray.origin = T_base_cam.translation();
  ray.direction = (T_base_cam.linear() * camera.ray_direction_cam(pixel_px)).normalized();
  return ray;
}

Polar angles_from_pixel(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                        const Eigen::Vector2d& pixel_px) {
  return polar_from_xyz(back_project(camera, T_base_cam, pixel_px).direction);
}

std::optional<Eigen::Vector2d> pixel_from_angles(const CameraModel& camera,
                                                 const Eigen::Isometry3d& T_base_cam, double hz_rad,
                                                 double v_rad) {
  const Eigen::Vector3d d_cam = T_base_cam.linear().transpose() * direction_from_angles(hz_rad, v_rad);
  const auto projection = camera.project(d_cam);
  if (!projection) return std::nullopt;
  return projection->pixel_px;
}

}  // namespace tachy::geometry
