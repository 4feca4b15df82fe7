// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_extraction.hpp"

#include <cmath>
#include <vector>

#include "tachy/core/calibration_model.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/rigid_registration.hpp"

namespace tachy::core {

using geometry::FitErrc;
using geometry::FitError;
using geometry::FitResult;

namespace {

FitError prefixed(std::string_view what, const FitError& e) { return FitError{e.code, std::string(what) + ": " + e.message}; }

/// Unit x of the first link frame, eqn. 3.23: base x projected normal to z₁,
/// or base y if x₀ is (nearly) along the standing axis.
Eigen::Vector3d first_frame_x(const Eigen::Vector3d& z1) {
  for (const Eigen::Vector3d& axis : {Eigen::Vector3d::UnitX().eval(), Eigen::Vector3d::UnitY().eval()}) {
    const Eigen::Vector3d projected = axis - axis.dot(z1) * z1;
    if (projected.norm() > 1e-3) return projected.normalized();
  }
  return Eigen::Vector3d::UnitZ();  // unreachable: x₀ and y₀ cannot both be along z₁
}

}  // namespace

FitResult<GreedyExtraction> extract_dh_model(std::span<const CalibrationSample> samples,
                                             const geometry::CameraModel& camera) {
  std::vector<Eigen::Vector3d> joint1_points, joint2_points;
  std::vector<const CalibrationSample*> estimation;
  double joint2_phi_sum = 0.0;
  for (const auto& s : samples) {
    if (s.set == CalibrationSet::kJoint1) joint1_points.push_back(s.edm_near);
    if (s.set == CalibrationSet::kJoint2) {
      joint2_points.push_back(s.edm_near);
      joint2_phi_sum += geometry::wrap_pi(s.q.phi_rad);
    }
    if (s.set != CalibrationSet::kCrossValidation) estimation.push_back(&s);
  }
  for (const auto& [name, points] : {std::pair{"joint 1", &joint1_points}, std::pair{"joint 2", &joint2_points}}) {
    if (points->size() < kMinCalibrationSamplesPerJoint) {
      return FitError{FitErrc::kTooFewPoints, std::string(name) + " sweep has " + std::to_string(points->size()) +
                                                  " samples, at least " +
                                                  std::to_string(kMinCalibrationSamplesPerJoint) + " are needed"};
    }
  }

  // 1. Circular features with the sign of eqn. 3.14 (samples in increasing control order).
  auto c1 = geometry::fit_circle(joint1_points);
  if (!c1) return prefixed("joint 1 circle", c1.error());
  auto c2 = geometry::fit_circle(joint2_points);
  if (!c2) return prefixed("joint 2 circle", c2.error());
  const Eigen::Vector3d z1 = c1->circle.normal;
  const Eigen::Vector3d z2 = c2->circle.normal;

  // 2. First link frame and base transform (3.22, 3.23, 3.27, 3.28).
  const Eigen::Vector3d o1 = c1->circle.centre;
  const Eigen::Vector3d x1 = first_frame_x(z1);
  Eigen::Isometry3d M_B = Eigen::Isometry3d::Identity();
  M_B.linear() << x1, z1.cross(x1), z1;
  M_B.translation() = o1;

  // 3. Common normal of the joint axes (3.15–3.21) and frame 2 (3.24).
  auto normal = geometry::closest_points(geometry::Line3{o1, z1}, geometry::Line3{c2->circle.centre, z2});
  if (!normal) return prefixed("joint axes", normal.error());
  if (normal->constellation == geometry::LineConstellation::kParallel) {
    return FitError{FitErrc::kInvalidArgument,
                    "joint axes are parallel: the trunnion axis must cross the standing axis at an angle"};
  }
  const Eigen::Vector3d x2 = z1.cross(z2).normalized();

  // 4. Link 1 by eqn. 3.25; the γ offset refers to the φ the joint-2 sweep ran at.
  const double phi_joint2 = joint2_phi_sum / static_cast<double>(joint2_points.size());
  geometry::DhLink link1;
  link1.d_m = (normal->on_first - o1).dot(z1);
  link1.a_m = (normal->on_second - normal->on_first).dot(x2);
  link1.alpha_rad = std::atan2(z1.cross(z2).dot(x2), z1.dot(z2));
  link1.gamma_offset_rad = geometry::wrap_pi(std::atan2(x1.cross(x2).dot(z1), x1.dot(x2)) - phi_joint2);
  const geometry::DhLink link2{};  // eqn. 3.26: frame 3 = frame 2 at θ = 0

  // 5. Tools (3.29–3.44): every estimation sample's points in frame 3.
  const geometry::DhModel chain({link1, link2}, M_B, Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  const auto constants = calibration_detail::camera_constants(camera);
  std::vector<Eigen::Vector3d> cam_a, cam_b, edm_a, edm_b;
  for (const CalibrationSample* s : estimation) {
    const Eigen::Isometry3d T_frame3_base = geometry::forward_kinematics(chain, s->q).T_base_frame3.inverse();
    const SamplePoints m = measured_points(*s);
    cam_a.push_back(constants.principal_cam);
    cam_a.push_back(constants.principal_cam + constants.x_hat_cam);
    cam_a.push_back(constants.principal_cam + constants.y_hat_cam);
    cam_b.push_back(T_frame3_base * m[kCamPrincipal]);
    cam_b.push_back(T_frame3_base * m[kCamX]);
    cam_b.push_back(T_frame3_base * m[kCamY]);
    edm_a.emplace_back(0.0, 0.0, kCalibrationNearDistanceM);
    edm_a.emplace_back(1.0, 0.0, kCalibrationNearDistanceM);
    edm_a.emplace_back(0.0, 0.0, kCalibrationFarDistanceM);
    edm_b.push_back(T_frame3_base * m[kEdmNear]);
    edm_b.push_back(T_frame3_base * m[kEdmX]);
    edm_b.push_back(T_frame3_base * m[kEdmFar]);
  }
  auto cam_fit = geometry::fit_rigid_transform(cam_a, cam_b);
  if (!cam_fit) return prefixed("camera tool transform", cam_fit.error());
  auto edm_fit = geometry::fit_rigid_transform(edm_a, edm_b);
  if (!edm_fit) return prefixed("EDM tool transform", edm_fit.error());

  return GreedyExtraction{geometry::DhModel({link1, link2}, M_B, edm_fit->T_b_a, cam_fit->T_b_a),
                          std::move(*c1),
                          std::move(*c2),
                          *normal,
                          cam_fit->rms_m,
                          edm_fit->rms_m};
}

}  // namespace tachy::core
