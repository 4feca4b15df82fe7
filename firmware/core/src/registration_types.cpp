// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_types.hpp"

#include <cmath>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

MeasuredPoint measured_point(double hz_rad, double v_rad, double distance_m) {
  MeasuredPoint p;
  p.hz_rad = hz_rad;
  p.v_rad = v_rad;
  p.distance_m = distance_m;
  p.p_instrument = geometry::xyz_from_polar({hz_rad, v_rad, distance_m});
  return p;
}

std::string_view to_string(PoseDof dof) { return dof == PoseDof::k4 ? "4dof" : "6dof"; }

std::optional<PoseDof> pose_dof_from_string(std::string_view text) {
  if (text == "4dof" || text == "4") return PoseDof::k4;
  if (text == "6dof" || text == "6") return PoseDof::k6;
  return std::nullopt;
}

double heading_rad(const Eigen::Isometry3d& T_cad_instrument) {
  // The instrument's Hz = 0 direction is its +y axis (eqn. 4.4); its azimuth
  // clockwise from CAD +y is atan2(x, y).
  const Eigen::Vector3d y_cad = T_cad_instrument.linear().col(1);
  return geometry::wrap_two_pi(std::atan2(y_cad.x(), y_cad.y()));
}

nlohmann::json pose_json(const Eigen::Isometry3d& T_cad_instrument) {
  const Eigen::Vector3d t = T_cad_instrument.translation();
  const Eigen::Matrix3d r = T_cad_instrument.linear();
  const Eigen::Quaterniond q(r);
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({r(i, 0), r(i, 1), r(i, 2)});
  return {{"position", {t.x(), t.y(), t.z()}},
          {"heading_rad", heading_rad(T_cad_instrument)},
          {"rotation", rows},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

PoseError pose_error(const Eigen::Isometry3d& T_true, const Eigen::Isometry3d& T_estimated) {
  PoseError e;
  e.translation_m = (T_true.translation() - T_estimated.translation()).norm();
  const Eigen::Matrix3d delta = T_true.linear().transpose() * T_estimated.linear();
  e.rotation_rad = Eigen::AngleAxisd(delta).angle();
  return e;
}

}  // namespace tachy::core
