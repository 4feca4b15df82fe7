// SPDX-License-Identifier: Apache-2.0
#include "tachy/sim/instrument_api.hpp"

#include <stdexcept>

#include "tachy/geometry/point_transfer.hpp"

namespace tachy::sim {

geometry::CameraModel camera_model(const CameraSpec& camera) {
  const auto& k = camera.intrinsics;
  return geometry::CameraModel(geometry::CameraIntrinsics{k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.width_px, k.height_px});
}

namespace {

const CameraSpec& checked_camera(const InstrumentProfile& profile) {
  if (!profile.camera.enabled) {
    throw std::invalid_argument("InstrumentApi: profile '" + profile.name + "' has no camera, so no IP_IMG");
  }
  return profile.camera;
}

}  // namespace

InstrumentApi::InstrumentApi(const InstrumentProfile& profile)
    : model_(profile.kinematics.model()), camera_(camera_model(checked_camera(profile))) {}

Eigen::Vector3d InstrumentApi::ip_dist(const geometry::JointAngles& q_true, double distance_m) const {
  return geometry::point_from_distance(model_, q_true, distance_m);
}

Eigen::Vector3d InstrumentApi::ip_img(const geometry::JointAngles& q_true, const Eigen::Vector2d& pixel_px,
                                      double ray_length_m) const {
  return geometry::point_from_pixel(model_, camera_, q_true, pixel_px, ray_length_m);
}

}  // namespace tachy::sim
