// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/dh_chain.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/rotations.hpp"

namespace tachy::geometry {

Eigen::Isometry3d dh_link_transform(const DhLink& link, double joint_rad) {
  // Closed form of Tz(d)·Rz(γ)·Tx(a)·Rx(α), eqn. 3.3; cheaper and exact in
  // the same places as the product.
  const double gamma = joint_rad + link.gamma_offset_rad;
  const double cg = std::cos(gamma);
  const double sg = std::sin(gamma);
  const double ca = std::cos(link.alpha_rad);
  const double sa = std::sin(link.alpha_rad);
  Eigen::Isometry3d M = Eigen::Isometry3d::Identity();
  M.linear() << cg, -sg * ca, sg * sa,  //
      sg, cg * ca, -cg * sa,            //
      0.0, sa, ca;
  M.translation() << link.a_m * cg, link.a_m * sg, link.d_m;
  return M;
}

namespace {

void check_link(const DhLink& link, int index) {
  if (!std::isfinite(link.d_m) || !std::isfinite(link.gamma_offset_rad) || !std::isfinite(link.a_m) ||
      !std::isfinite(link.alpha_rad)) {
    throw std::invalid_argument(
        fmt::format("DhModel: link {} has a non-finite parameter (d = {} m, gamma offset = {} rad, a = {} m, "
                    "alpha = {} rad)",
                    index, link.d_m, link.gamma_offset_rad, link.a_m, link.alpha_rad));
  }
}

void check_pose(const Eigen::Isometry3d& T, std::string_view name) {
  if (!T.translation().allFinite()) {
    throw std::invalid_argument(fmt::format("DhModel: {} has a non-finite translation", name));
  }
  if (!is_rotation(T.linear())) {
    throw std::invalid_argument(
        fmt::format("DhModel: {} is not a rigid transform (rotation part "
                    "is not orthonormal with det +1)",
                    name));
  }
}

}  // namespace

DhModel::DhModel(const std::array<DhLink, 2>& links, const Eigen::Isometry3d& T_base_frame1,
                 const Eigen::Isometry3d& T_frame3_edm, const Eigen::Isometry3d& T_frame3_cam)
    : links_(links), T_base_frame1_(T_base_frame1), T_frame3_edm_(T_frame3_edm), T_frame3_cam_(T_frame3_cam) {
  check_link(links_[0], 1);
  check_link(links_[1], 2);
  check_pose(T_base_frame1_, "base transform M_B");
  check_pose(T_frame3_edm_, "EDM tool transform");
  check_pose(T_frame3_cam_, "camera tool transform");
}

const Eigen::Isometry3d& DhModel::T_frame3_tool(Tool tool) const {
  return tool == Tool::kEdm ? T_frame3_edm_ : T_frame3_cam_;
}

ChainPoses forward_kinematics(const DhModel& model, const JointAngles& q) {
  ChainPoses out;
  out.T_base_frame1 = model.T_base_frame1();
  out.T_base_frame2 = out.T_base_frame1 * dh_link_transform(model.links()[0], q.phi_rad);
  out.T_base_frame3 = out.T_base_frame2 * dh_link_transform(model.links()[1], q.theta_rad);
  out.T_base_edm = out.T_base_frame3 * model.T_frame3_edm();
  out.T_base_cam = out.T_base_frame3 * model.T_frame3_cam();
  return out;
}

Eigen::Isometry3d tool_pose(const DhModel& model, Tool tool, const JointAngles& q) {
  return model.T_base_frame1() * dh_link_transform(model.links()[0], q.phi_rad) *
         dh_link_transform(model.links()[1], q.theta_rad) * model.T_frame3_tool(tool);
}

DhModel spherical_dh_model() {
  // Eqn. 4.1. Built from the elementary rotations rather than typed-in
  // matrices so that the test against eqn. 4.2 checks the composition.
  const std::array<DhLink, 2> links{DhLink{0.0, -kPi / 2, 0.0, kPi / 2}, DhLink{0.0, 0.0, 0.0, 0.0}};
  const Eigen::Isometry3d T_base_frame1 = rot_x_transform(kPi);
  const Eigen::Isometry3d T_frame3_tool =
      rot_z_transform(kPi) * rot_y_transform(kPi / 2) * rot_x_transform(-kPi / 2);
  return DhModel(links, T_base_frame1, T_frame3_tool, T_frame3_tool);
}

DhModel exemplary_device_dh_model() {
  // Table 4.5: (alpha, a, gamma = q + offset, d) per joint.
  const std::array<DhLink, 2> links{
      DhLink{.d_m = 0.0, .gamma_offset_rad = -1.5203, .a_m = 0.0, .alpha_rad = 1.570808},
      DhLink{.d_m = 0.0684e-3, .gamma_offset_rad = -0.4432e-3, .a_m = -0.1117e-3, .alpha_rad = 0.2055e-3}};
  // Table 4.6: (alpha, beta, gamma) by eqn. A.5, then (tx, ty, tz).
  const Eigen::Isometry3d T_base_frame1 =
      transform_from_euler({3.1416, 0.0, 0.0504}, {5.915e-9, 7.216e-9, 3.312e-9});
  const Eigen::Isometry3d T_frame3_cam =
      transform_from_euler({-1.5020, 1.5646, 3.2103}, {-0.1451e-3, -2.152e-9, 0.1505e-3});
  const Eigen::Isometry3d T_frame3_edm =
      transform_from_euler({-1.4219, 1.5693, 3.2910}, {0.1421e-3, 1.415e-6, -9.014e-5});
  return DhModel(links, T_base_frame1, T_frame3_edm, T_frame3_cam);
}

}  // namespace tachy::geometry
