// SPDX-License-Identifier: Apache-2.0
// The forward kinematic model of a robotic total station: a Denavit–Hartenberg
// RR chain (thesis sec. 3.1) between a base transform and two tool transforms,
// one for the EDM and one for the camera (eqn. 3.4).
//
// Pinocchio style: DhModel is immutable and validated once; forward kinematics
// are free functions of (model, joint values).
//
// Frames: "base" is the instrument's reference frame C_0 (in the spherical
// model the frame of eqn. 4.4: x east, y north = Hz 0, z up). DH frame 1 is
// fixed to the base with z along the standing axis (joint 1); frame 2 turns
// with the alidade, z along the trunnion axis (joint 2); frame 3 is the last
// link frame (the telescope). The EDM tool frame has its beam along +z
// (eqn. 3.39); the camera tool frame has z along the optical axis, x along
// image u and y along image v (sec. 3.1.10).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

namespace tachy::geometry {

/// One revolute DH link, thesis eqn. 3.2: Q_i = (d_i, γ_i, α_i, a_i) with
/// γ_i = q_i + gamma_offset_rad for the joint value q_i.
struct DhLink {
  double d_m = 0.0;               ///< offset along z_i (applied before γ_i; commutes with it)
  double gamma_offset_rad = 0.0;  ///< γ_i − q_i, e.g. −π/2 for joint 1 in Table 4.1
  double a_m = 0.0;               ///< link length along x_{i+1}
  double alpha_rad = 0.0;         ///< link twist about x_{i+1}
};

/// The instrument's joint control values: φ turns joint 1 (Hz), θ joint 2 (V).
/// In the spherical model they are exactly Hz and V of eqn. 4.4.
struct JointAngles {
  double phi_rad = 0.0;
  double theta_rad = 0.0;
};

enum class Tool { kEdm, kCamera };

/// M_{i,i+1} = Tz(d)·Rz(γ)·Tx(a)·Rx(α) with γ = joint_rad + gamma_offset_rad
/// (thesis eqns. 3.2, 3.3): the pose of frame i+1 in frame i.
Eigen::Isometry3d dh_link_transform(const DhLink& link, double joint_rad);

/// An RR chain M_{B,T}^{(k)} = M_B · M_{1,2}(φ) · M_{2,3}(θ) · M_T^{(k)} (eqn. 3.4).
/// Invariant: every parameter is finite and every rotation proper (checked by
/// the constructor, which throws std::invalid_argument naming the culprit).
class DhModel {
 public:
  /// T_base_frame1 is M_B; T_frame3_edm and T_frame3_cam are M_T^{(EDM)} and
  /// M_T^{(CAM)} (thesis Tables 4.2, 4.6).
  DhModel(const std::array<DhLink, 2>& links, const Eigen::Isometry3d& T_base_frame1,
          const Eigen::Isometry3d& T_frame3_edm, const Eigen::Isometry3d& T_frame3_cam);

  const std::array<DhLink, 2>& links() const { return links_; }
  const Eigen::Isometry3d& T_base_frame1() const { return T_base_frame1_; }
  const Eigen::Isometry3d& T_frame3_edm() const { return T_frame3_edm_; }
  const Eigen::Isometry3d& T_frame3_cam() const { return T_frame3_cam_; }
  const Eigen::Isometry3d& T_frame3_tool(Tool tool) const;

 private:
  std::array<DhLink, 2> links_;
  Eigen::Isometry3d T_base_frame1_;
  Eigen::Isometry3d T_frame3_edm_;
  Eigen::Isometry3d T_frame3_cam_;
};

/// Every frame of the chain for one joint setting, all in the base frame.
struct ChainPoses {
  Eigen::Isometry3d T_base_frame1;  ///< z: standing axis (joint 1)
  Eigen::Isometry3d T_base_frame2;  ///< z: trunnion axis (joint 2)
  Eigen::Isometry3d T_base_frame3;  ///< last link frame
  Eigen::Isometry3d T_base_edm;     ///< M_{B,T}^{(EDM)}
  Eigen::Isometry3d T_base_cam;     ///< M_{B,T}^{(CAM)}
};

/// Forward kinematics, eqn. 3.4, for every frame of the chain.
ChainPoses forward_kinematics(const DhModel& model, const JointAngles& q);

/// M_{B,T}^{(k)} for one tool (eqn. 3.4): maps tool coordinates into base.
Eigen::Isometry3d tool_pose(const DhModel& model, Tool tool, const JointAngles& q);

/// The simplified spherical model (thesis eqn. 4.1; Tables 4.1/4.2 rounded to
/// multiples of π/2 as in sec. 4.2): M_B = Rx(π), M_{1,2} = Rz(φ − π/2)Rx(π/2),
/// M_{2,3} = Rz(θ), M_T = Rz(π)Ry(π/2)Rx(−π/2) for both tools. Its EDM pose is
/// eqn. 4.2 and its EDM point at distance d is eqn. 4.4.
DhModel spherical_dh_model();

/// A non-ideal device like the thesis' exemplary RTS after SQP refinement
/// (Tables 4.5, 4.6, values as printed): sub-millimetre link offsets, a
/// 1.5″ standing-axis tilt (α_B = 3.1416 ≠ π), index offsets and tool tilts
/// of a few 1e-4 rad. Net effect against the spherical model: the EDM beam
/// leaves the base origin by < 0.05 mm and points up to ~0.1 mrad (20″) off;
/// the camera axis is 0.63 mrad off the beam and rolled by ~6 mrad.
/// One departure: Table 4.6 prints α = −1.4632 for the camera, which tilts
/// the optical axis by 39 mrad (2.3°) against the EDM beam and contradicts
/// the 2e-5 m camera error of Table 4.4; the camera keeps α = −1.5020 of
/// Table 4.2. Intended as ground truth for simulation and calibration work.
DhModel exemplary_device_dh_model();

}  // namespace tachy::geometry
