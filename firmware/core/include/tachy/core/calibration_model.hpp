// SPDX-License-Identifier: Apache-2.0
// The 26 model parameters of thesis eqn. 4.11 and the points a model predicts
// for one calibration sample — shared by the model error (eqn. 3.45) and the
// refinement (sec. 4.6), so both judge a model by the very same points.
//
// S_o = (r_B, t_B, Q_1, Q_2, r_CAM, t_CAM, r_EDM, t_EDM): 3 + 3 + 4 + 4 + 3 +
// 3 + 3 + 3 = 26. The rotations r are parameterised as small rotations about
// x, y, z applied after a reference rotation (the greedy estimate):
// R = R_ref·Rx(r_x)·Ry(r_y)·Rz(r_z). The tool rotations of the thesis'
// device sit at Euler β ≈ π/2 (Table 4.6), the gimbal lock of eqn. A.5, where
// Euler angles are a degenerate chart; the local chart is regular there.
// Reported angles are Euler angles of eqn. A.5 again.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <string_view>

#include "tachy/core/calibration_plan.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

namespace tachy::core {

inline constexpr int kCalibrationParameterCount = 26;
using CalibrationVector = Eigen::Matrix<double, kCalibrationParameterCount, 1>;

/// Index of each parameter in the 26-vector, in the order of eqn. 4.11.
namespace calibration_index {
inline constexpr int kBaseRotation = 0;      ///< r_B (3)
inline constexpr int kBaseTranslation = 3;  ///< t_B (3), m
inline constexpr int kLink1 = 6;            ///< Q_1: alpha, a, gamma_offset, d
inline constexpr int kLink2 = 10;           ///< Q_2
inline constexpr int kCameraRotation = 14;
inline constexpr int kCameraTranslation = 17;
inline constexpr int kEdmRotation = 20;
inline constexpr int kEdmTranslation = 23;
/// Offsets within a Q_i block.
inline constexpr int kAlpha = 0;
inline constexpr int kA = 1;
inline constexpr int kGammaOffset = 2;
inline constexpr int kD = 3;
}  // namespace calibration_index

/// Stable parameter names ("base.r_x", "link1.alpha", "tool_cam.t_z", …).
std::string_view calibration_parameter_name(int index);
/// Translations (bounded by ±t_max in eqn. 4.10) versus angles.
bool is_translation_parameter(int index);

/// A model as a point in parameter space: reference rotations plus the
/// 26-vector. At p with zero rotation entries it is exactly `to_model()` of
/// the model it was made from.
struct CalibrationParameters {
  Eigen::Matrix3d R_base_ref = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_cam_ref = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d R_edm_ref = Eigen::Matrix3d::Identity();
  CalibrationVector p = CalibrationVector::Zero();
};

CalibrationParameters parameters_from_model(const geometry::DhModel& model);
geometry::DhModel model_from_parameters(const CalibrationParameters& parameters);

/// The six points compared per sample (thesis sec. 3.2 with the frames of
/// eqns. 3.35 and 3.43): EDM d₁ = IP_DIST(1 m), d₂ = IP_DIST(2 m) and
/// d₁ + x_EDM; camera x₁ = IP_IMG(c, 1 m), x₁ + x̂ and x₁ + ŷ, where x̂, ŷ
/// are the unit directions from x₁ to the u and v neighbour pixels' points
/// and x_EDM is x̂ projected onto the plane normal to the beam (eqn. 3.42).
/// Method A uses the EDM points 0, 1 and the camera point 3 (positions along
/// the EDM ray and the principal ray); method B all six (rotations about both
/// rays too).
enum SamplePoint : int { kEdmNear = 0, kEdmFar = 1, kEdmX = 2, kCamPrincipal = 3, kCamX = 4, kCamY = 5 };
using SamplePoints = std::array<Eigen::Vector3d, 6>;

/// The measured six points of a sample.
SamplePoints measured_points(const CalibrationSample& sample);

/// The six points `model` predicts at the sample's control values, through
/// the point transfer functions of Table 3.2 (eqns. 3.38, 3.47).
SamplePoints predicted_points(const geometry::DhModel& model, const geometry::CameraModel& camera,
                              const geometry::JointAngles& q);

/// The EDM roll convention of sec. 3.1.11: `model` with its EDM tool turned
/// about the beam so that its x axis is the camera's x̂ projected normal to
/// the beam (eqn. 3.42). Only this roll is observable through IP_DIST and
/// IP_IMG, so ground truth is compared in this form.
geometry::DhModel with_conventional_edm_roll(const geometry::DhModel& model, const geometry::CameraModel& camera);

// --- templated kinematics for automatic differentiation ----------------------

namespace calibration_detail {

template <class S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <class S>
using Vec3 = Eigen::Matrix<S, 3, 1>;

template <class S>
struct Pose {
  Mat3<S> R;
  Vec3<S> t;
  Pose operator*(const Pose& o) const { return {R * o.R, R * o.t + t}; }
  Vec3<S> operator*(const Vec3<S>& x) const { return R * x + t; }
};

template <class S>
Mat3<S> local_rotation(const Eigen::Matrix3d& R_ref, const S& rx, const S& ry, const S& rz) {
  using std::cos;
  using std::sin;
  Mat3<S> X, Y, Z;
  const S one(1.0), zero(0.0);
  X << one, zero, zero, zero, cos(rx), -sin(rx), zero, sin(rx), cos(rx);
  Y << cos(ry), zero, sin(ry), zero, one, zero, -sin(ry), zero, cos(ry);
  Z << cos(rz), -sin(rz), zero, sin(rz), cos(rz), zero, zero, zero, one;
  return R_ref.cast<S>() * (X * Y * Z);
}

/// Eqn. 3.3 with γ = q + gamma_offset.
template <class S>
Pose<S> dh_link(const S& alpha, const S& a, const S& gamma, const S& d) {
  using std::cos;
  using std::sin;
  const S cg = cos(gamma), sg = sin(gamma), ca = cos(alpha), sa = sin(alpha);
  Pose<S> M;
  M.R << cg, -sg * ca, sg * sa, sg, cg * ca, -cg * sa, S(0.0), sa, ca;
  M.t << a * cg, a * sg, d;
  return M;
}

/// Camera-frame constants of the predicted camera points: the principal
/// ray's point at 1 m and the unit directions x̂, ŷ towards the neighbours'.
struct CameraConstants {
  Eigen::Vector3d principal_cam;
  Eigen::Vector3d x_hat_cam;
  Eigen::Vector3d y_hat_cam;
};
CameraConstants camera_constants(const geometry::CameraModel& camera);

/// The pose of frame 3 (after both joints) on the parameter vector `p`.
template <class S>
Pose<S> frame3_pose(const CalibrationParameters& ref, const Eigen::Matrix<S, kCalibrationParameterCount, 1>& p,
                    const geometry::JointAngles& q) {
  namespace ix = calibration_index;
  const Pose<S> base{local_rotation<S>(ref.R_base_ref, p[ix::kBaseRotation], p[ix::kBaseRotation + 1],
                                       p[ix::kBaseRotation + 2]),
                     Vec3<S>(p[ix::kBaseTranslation], p[ix::kBaseTranslation + 1], p[ix::kBaseTranslation + 2])};
  const Pose<S> l1 = dh_link<S>(p[ix::kLink1 + ix::kAlpha], p[ix::kLink1 + ix::kA],
                                S(q.phi_rad) + p[ix::kLink1 + ix::kGammaOffset], p[ix::kLink1 + ix::kD]);
  const Pose<S> l2 = dh_link<S>(p[ix::kLink2 + ix::kAlpha], p[ix::kLink2 + ix::kA],
                                S(q.theta_rad) + p[ix::kLink2 + ix::kGammaOffset], p[ix::kLink2 + ix::kD]);
  return base * l1 * l2;
}

/// A tool's pose in the base frame: frame 3 times the tool transform whose
/// rotation starts at index `rotation` and translation at `translation`.
template <class S>
Pose<S> tool_pose(const Pose<S>& frame3, const Eigen::Matrix3d& R_ref,
                  const Eigen::Matrix<S, kCalibrationParameterCount, 1>& p, int rotation, int translation) {
  return frame3 * Pose<S>{local_rotation<S>(R_ref, p[rotation], p[rotation + 1], p[rotation + 2]),
                          Vec3<S>(p[translation], p[translation + 1], p[translation + 2])};
}

/// IP_DIST (eqn. 3.38) on the parameter vector `p`: the EDM tool's point at
/// distance d along its beam.
template <class S>
Vec3<S> edm_point(const CalibrationParameters& ref, const Eigen::Matrix<S, kCalibrationParameterCount, 1>& p,
                  const geometry::JointAngles& q, double distance_m) {
  namespace ix = calibration_index;
  const Pose<S> edm = tool_pose<S>(frame3_pose<S>(ref, p, q), ref.R_edm_ref, p, ix::kEdmRotation, ix::kEdmTranslation);
  return edm.t + Vec3<S>(edm.R.col(2)) * S(distance_m);
}

/// predicted_points on the parameter vector `p` (any scalar type).
template <class S>
std::array<Vec3<S>, 6> predict(const CalibrationParameters& ref,
                               const Eigen::Matrix<S, kCalibrationParameterCount, 1>& p,
                               const CameraConstants& constants, const geometry::JointAngles& q) {
  namespace ix = calibration_index;
  const Pose<S> frame3 = frame3_pose<S>(ref, p, q);
  const Pose<S> cam_pose = tool_pose<S>(frame3, ref.R_cam_ref, p, ix::kCameraRotation, ix::kCameraTranslation);
  const Pose<S> edm = tool_pose<S>(frame3, ref.R_edm_ref, p, ix::kEdmRotation, ix::kEdmTranslation);
  std::array<Vec3<S>, 6> out;
  const Vec3<S> beam = edm.R.col(2);
  out[kEdmNear] = edm.t + beam * S(kCalibrationNearDistanceM);
  out[kEdmFar] = edm.t + beam * S(kCalibrationFarDistanceM);
  out[kEdmX] = out[kEdmNear] + Vec3<S>(edm.R.col(0));
  out[kCamPrincipal] = cam_pose * Vec3<S>(constants.principal_cam.template cast<S>());
  out[kCamX] = out[kCamPrincipal] + cam_pose.R * constants.x_hat_cam.template cast<S>();
  out[kCamY] = out[kCamPrincipal] + cam_pose.R * constants.y_hat_cam.template cast<S>();
  return out;
}

}  // namespace calibration_detail

}  // namespace tachy::core
