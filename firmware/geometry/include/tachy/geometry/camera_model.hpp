// SPDX-License-Identifier: Apache-2.0
// Pinhole model of the telescope camera (thesis eqn. 3.29 with skew s = 0 and
// no lens distortion, as in the thesis) and the camera ↔ base-frame maps built
// on a camera tool pose T_base_cam = M_{B,T}^{(CAM)} (eqn. 3.4).
//
// Pixel coordinates: u to the right (columns), v down (rows), in pixels;
// (0, 0) is the centre of the top-left pixel, so the image covers
// [−0.5, width − 0.5) × [−0.5, height − 0.5). Camera frame: z along the
// optical axis (forward), x along +u, y along +v (sec. 3.1.10).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>

#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::geometry {

/// K of eqn. 3.29. Focal lengths and principal point in pixels.
struct CameraIntrinsics {
  double fx_px = 0.0;
  double fy_px = 0.0;
  double cx_px = 0.0;
  double cy_px = 0.0;
  int width_px = 0;
  int height_px = 0;
};

/// A projected point: its pixel, and its depth along the optical axis.
struct PixelProjection {
  Eigen::Vector2d pixel_px;
  double depth_m = 0.0;       ///< z in the camera frame, > 0
  bool inside_image = false;  ///< pixel within the image bounds
};

/// Invariant: fx, fy > 0, principal point finite, width and height > 0
/// (checked by the constructor; std::invalid_argument otherwise).
class CameraModel {
 public:
  explicit CameraModel(const CameraIntrinsics& intrinsics);

  const CameraIntrinsics& intrinsics() const { return intrinsics_; }
  /// K of eqn. 3.29 (s = 0).
  Eigen::Matrix3d K() const;
  Eigen::Vector2d principal_point_px() const { return {intrinsics_.cx_px, intrinsics_.cy_px}; }
  bool contains(const Eigen::Vector2d& pixel_px) const;

  /// Pixel of a point in the camera frame; nullopt when the point is behind
  /// the camera or in its principal plane (z ≤ 0), where it has no image.
  std::optional<PixelProjection> project(const Eigen::Vector3d& p_cam) const;

  /// Unit direction, in the camera frame, of the view ray through a pixel:
  /// K⁻¹·û normalised (eqn. 3.47 in camera coordinates). Always z > 0.
  Eigen::Vector3d ray_direction_cam(const Eigen::Vector2d& pixel_px) const;

 private:
  CameraIntrinsics intrinsics_;
};

/// û = P_CAM · T_base_cam⁻¹ · x̂ (eqns. 3.29, A.23). nullopt: behind the camera.
std::optional<PixelProjection> project_point(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                                             const Eigen::Vector3d& p_base);

/// Back-projection of a pixel to its metric view ray in the base frame,
/// eqn. 3.47 / A.24: X(û, μ) = μ·M⁻¹û/|M⁻¹û| − M⁻¹p₄ with P = [M | p₄] =
/// K·[Rᵀ | −Rᵀt]; here M⁻¹û = R·K⁻¹û and −M⁻¹p₄ = t, evaluated in that form
/// so no 3×3 inverse is formed. The ray starts at the camera centre with a
/// unit direction, so ray.at(μ) is X(û, μ): the point at ray length μ metres.
Ray back_project(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                 const Eigen::Vector2d& pixel_px);

/// The direction (Hz, V) of the view ray through a pixel, as in thesis
/// eqn. 5.1: F(X(u, 1)) with F of eqn. 4.8. Returned as Polar with
/// distance_m = 1. This is the ray's direction, so it is exact even when the
/// camera centre is off the base origin; eqn. 5.1 takes the point at 1 m and
/// agrees with it when the camera centre is at the origin (spherical model).
Polar angles_from_pixel(const CameraModel& camera, const Eigen::Isometry3d& T_base_cam,
                        const Eigen::Vector2d& pixel_px);

/// The pixel at which the direction (Hz, V) appears — the inverse of
/// angles_from_pixel: a point at infinity in that direction. nullopt when
/// the direction points behind the camera. The pixel may lie outside the
/// image; check with CameraModel::contains.
std::optional<Eigen::Vector2d> pixel_from_angles(const CameraModel& camera,
                                                 const Eigen::Isometry3d& T_base_cam, double hz_rad,
                                                 double v_rad);

}  // namespace tachy::geometry
