// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_model.hpp"

#include <stdexcept>

#include "tachy/geometry/point_transfer.hpp"

namespace tachy::core {

namespace ix = calibration_index;
using geometry::DhLink;
using geometry::DhModel;

namespace {

constexpr std::array<std::string_view, kCalibrationParameterCount> kNames{
    "base.r_x",       "base.r_y",       "base.r_z",           "base.t_x",       "base.t_y",
    "base.t_z",       "link1.alpha",    "link1.a",            "link1.gamma_offset", "link1.d",
    "link2.alpha",    "link2.a",        "link2.gamma_offset", "link2.d",        "tool_cam.r_x",
    "tool_cam.r_y",   "tool_cam.r_z",   "tool_cam.t_x",       "tool_cam.t_y",   "tool_cam.t_z",
    "tool_edm.r_x",   "tool_edm.r_y",   "tool_edm.r_z",       "tool_edm.t_x",   "tool_edm.t_y",
    "tool_edm.t_z"};

Eigen::Vector3d unit(const Eigen::Vector3d& v) { return v.normalized(); }

void put_link(CalibrationVector& p, int at, const DhLink& l) {
  p[at + ix::kAlpha] = l.alpha_rad;
  p[at + ix::kA] = l.a_m;
  p[at + ix::kGammaOffset] = l.gamma_offset_rad;
  p[at + ix::kD] = l.d_m;
}

DhLink get_link(const CalibrationVector& p, int at) {
  return DhLink{.d_m = p[at + ix::kD],
                .gamma_offset_rad = p[at + ix::kGammaOffset],
                .a_m = p[at + ix::kA],
                .alpha_rad = p[at + ix::kAlpha]};
}

Eigen::Isometry3d pose(const Eigen::Matrix3d& R_ref, const CalibrationVector& p, int rotation, int translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = calibration_detail::local_rotation<double>(R_ref, p[rotation], p[rotation + 1], p[rotation + 2]);
  T.translation() = p.segment<3>(translation);
  return T;
}

}  // namespace

std::string_view calibration_parameter_name(int index) {
  if (index < 0 || index >= kCalibrationParameterCount) throw std::out_of_range("calibration parameter index");
  return kNames[static_cast<std::size_t>(index)];
}

bool is_translation_parameter(int index) {
  const bool in_block = (index >= ix::kBaseTranslation && index < ix::kLink1) ||
                        (index >= ix::kCameraTranslation && index < ix::kEdmRotation) ||
                        index >= ix::kEdmTranslation;
  const bool link_length = index == ix::kLink1 + ix::kA || index == ix::kLink1 + ix::kD ||
                           index == ix::kLink2 + ix::kA || index == ix::kLink2 + ix::kD;
  return in_block || link_length;
}

CalibrationParameters parameters_from_model(const DhModel& model) {
  CalibrationParameters out;
  out.R_base_ref = model.T_base_frame1().linear();
  out.R_cam_ref = model.T_frame3_cam().linear();
  out.R_edm_ref = model.T_frame3_edm().linear();
  out.p.segment<3>(ix::kBaseTranslation) = model.T_base_frame1().translation();
  put_link(out.p, ix::kLink1, model.links()[0]);
  put_link(out.p, ix::kLink2, model.links()[1]);
  out.p.segment<3>(ix::kCameraTranslation) = model.T_frame3_cam().translation();
  out.p.segment<3>(ix::kEdmTranslation) = model.T_frame3_edm().translation();
  return out;
}

DhModel model_from_parameters(const CalibrationParameters& c) {
  return DhModel({get_link(c.p, ix::kLink1), get_link(c.p, ix::kLink2)},
                 pose(c.R_base_ref, c.p, ix::kBaseRotation, ix::kBaseTranslation),
                 pose(c.R_edm_ref, c.p, ix::kEdmRotation, ix::kEdmTranslation),
                 pose(c.R_cam_ref, c.p, ix::kCameraRotation, ix::kCameraTranslation));
}

SamplePoints measured_points(const CalibrationSample& s) {
  SamplePoints out;
  const Eigen::Vector3d beam = unit(s.edm_far - s.edm_near);
  const Eigen::Vector3d x_cam = unit(s.cam_u - s.cam_principal);
  out[kEdmNear] = s.edm_near;
  out[kEdmFar] = s.edm_far;
  out[kEdmX] = s.edm_near + unit(x_cam - x_cam.dot(beam) * beam);  // eqn. 3.42
  out[kCamPrincipal] = s.cam_principal;
  out[kCamX] = s.cam_principal + x_cam;                              // eqn. 3.35
  out[kCamY] = s.cam_principal + unit(s.cam_v - s.cam_principal);
  return out;
}

SamplePoints predicted_points(const DhModel& model, const geometry::CameraModel& camera,
                              const geometry::JointAngles& q) {
  const auto pixels = calibration_pixels(camera);
  SamplePoints out;
  out[kEdmNear] = geometry::point_from_distance(model, q, kCalibrationNearDistanceM);
  out[kEdmFar] = geometry::point_from_distance(model, q, kCalibrationFarDistanceM);
  out[kEdmX] = out[kEdmNear] + geometry::tool_pose(model, geometry::Tool::kEdm, q).linear().col(0);
  const double mu = kCalibrationCameraRayLengthM;
  out[kCamPrincipal] = geometry::point_from_pixel(model, camera, q, pixels[0], mu);
  out[kCamX] = out[kCamPrincipal] + unit(geometry::point_from_pixel(model, camera, q, pixels[1], mu) - out[kCamPrincipal]);
  out[kCamY] = out[kCamPrincipal] + unit(geometry::point_from_pixel(model, camera, q, pixels[2], mu) - out[kCamPrincipal]);
  return out;
}

DhModel with_conventional_edm_roll(const DhModel& model, const geometry::CameraModel& camera) {
  const auto constants = calibration_detail::camera_constants(camera);
  const Eigen::Vector3d x_cam = model.T_frame3_cam().linear() * constants.x_hat_cam;
  const Eigen::Vector3d z = model.T_frame3_edm().linear().col(2);
  const Eigen::Vector3d x = unit(x_cam - x_cam.dot(z) * z);
  Eigen::Isometry3d edm = model.T_frame3_edm();
  edm.linear().col(0) = x;
  edm.linear().col(1) = z.cross(x);
  edm.linear().col(2) = z;
  return DhModel(model.links(), model.T_base_frame1(), edm, model.T_frame3_cam());
}

namespace calibration_detail {

CameraConstants camera_constants(const geometry::CameraModel& camera) {
  const auto pixels = calibration_pixels(camera);
  const double mu = kCalibrationCameraRayLengthM;
  const Eigen::Vector3d p0 = mu * camera.ray_direction_cam(pixels[0]);
  const Eigen::Vector3d pu = mu * camera.ray_direction_cam(pixels[1]);
  const Eigen::Vector3d pv = mu * camera.ray_direction_cam(pixels[2]);
  return {p0, unit(pu - p0), unit(pv - p0)};
}

}  // namespace calibration_detail

}  // namespace tachy::core
