// SPDX-License-Identifier: Apache-2.0
// Elementary rotations, Euler angles and rigid transforms as the thesis
// defines them (appendix A.2.1, A.3.3). Every kinematic model in tachy is
// composed from these, so the conventions live in exactly one place.
//
// Conventions: right-handed frames; a rotation by a positive angle turns
// counter-clockwise when seen from the tip of its axis (eqn. A.4). Poses are
// Eigen::Isometry3d named T_a_b: p_a = T_a_b * p_b.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace tachy::geometry {

/// Rotation about the x axis (thesis eqn. A.4): maps +y towards +z.
Eigen::Matrix3d rot_x(double alpha_rad);
/// Rotation about the y axis (eqn. A.4): maps +z towards +x.
Eigen::Matrix3d rot_y(double beta_rad);
/// Rotation about the z axis (eqn. A.4): maps +x towards +y.
Eigen::Matrix3d rot_z(double gamma_rad);

/// Pure translations T_x, T_y, T_z (eqn. A.6).
Eigen::Isometry3d trans_x(double x_m);
Eigen::Isometry3d trans_y(double y_m);
Eigen::Isometry3d trans_z(double z_m);

/// Homogeneous forms of eqn. A.4, for composing chains such as eqn. 3.2.
Eigen::Isometry3d rot_x_transform(double alpha_rad);
Eigen::Isometry3d rot_y_transform(double beta_rad);
Eigen::Isometry3d rot_z_transform(double gamma_rad);

/// Euler angles (α, β, γ) as listed in thesis Tables 4.2 and 4.6.
struct EulerAngles {
  double alpha_rad = 0.0;  ///< about x, applied first
  double beta_rad = 0.0;   ///< about y
  double gamma_rad = 0.0;  ///< about z, applied last
};

/// R = Rz(γ)·Ry(β)·Rx(α) (thesis eqn. A.5).
Eigen::Matrix3d rotation_from_euler(const EulerAngles& angles);

/// Inverse of eqn. A.5 with β ∈ [−π/2, π/2] and α, γ ∈ (−π, π]. At gimbal
/// lock (cos β = 0, where only γ ∓ α is defined) α is reported as 0. Close to
/// it the angles lose precision as 1/cos β, but the rotation they compose to
/// stays accurate.
EulerAngles euler_from_rotation(const Eigen::Matrix3d& R);

/// The transform p_a = R_a_b·p_b + t_a_b. Throws std::invalid_argument when R
/// is not a proper rotation (|RᵀR − I| or |det R − 1| above 1e-9) or an entry
/// is not finite.
Eigen::Isometry3d make_transform(const Eigen::Matrix3d& R_a_b, const Eigen::Vector3d& t_a_b_m);

/// One row of thesis Table 4.2/4.6: rotation by eqn. A.5, then translation.
Eigen::Isometry3d transform_from_euler(const EulerAngles& angles, const Eigen::Vector3d& t_m);

/// True when R is orthonormal with det +1 to within `tolerance`.
bool is_rotation(const Eigen::Matrix3d& R, double tolerance = 1e-9);

/// The proper rotation nearest to M in the Frobenius norm (SVD with the
/// determinant correction of thesis eqn. A.19). Throws std::invalid_argument
/// when M has rank < 2 (no unique answer) or an entry is not finite.
Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M);

/// A coordinate frame given by origin and axes, all expressed in one common
/// frame W (metres for the origin, unit-free axes). Axes measured from an
/// instrument need not be exactly orthonormal; see relative_pose.
struct Frame {
  Eigen::Vector3d origin_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d x_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d y_axis = Eigen::Vector3d::UnitY();
  Eigen::Vector3d z_axis = Eigen::Vector3d::UnitZ();
};

/// T_W_f: maps coordinates in frame f into the common frame W. The rotation
/// is the nearest proper rotation to [x y z] (the SVD fit of eqn. A.22 with
/// the canonical axes as the first point set), so slightly non-orthogonal
/// axes are accepted; degenerate ones throw std::invalid_argument.
Eigen::Isometry3d pose_of_frame(const Frame& f);

/// Thesis eqn. A.22: the pose of frame f1 with respect to frame f0, i.e.
/// T_f0_f1 = T_W_f0⁻¹·T_W_f1 (maps f1 coordinates into f0 coordinates).
/// When f0 is W itself this is M_B of eqns. 3.27/3.28.
Eigen::Isometry3d relative_pose(const Frame& f0, const Frame& f1);

}  // namespace tachy::geometry
