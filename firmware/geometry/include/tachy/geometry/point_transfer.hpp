// SPDX-License-Identifier: Apache-2.0
// Point transfer functions of thesis Table 3.2 on a DhModel: forward
// transforms (FT), forward projections (FP), inverse projections (IP), and
// inverse kinematics (IK) for the EDM and the camera.
//
// All points are in metres; p_base in the model's base frame, p_edm / p_cam
// in the tool frames of dh_chain.hpp. Joint values are (φ, θ) of JointAngles.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string_view>

#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

namespace tachy::geometry {

// --- FT: forward kinematic point transforms ---------------------------------

/// FT_{B,k}: x_B = M_{B,k}(φ, θ)·x_k.
Eigen::Vector3d base_from_tool(const DhModel& model, Tool tool, const JointAngles& q,
                               const Eigen::Vector3d& p_tool);
/// FT_{B,k}⁻¹: x_k = M_{B,k}(φ, θ)⁻¹·x_B.
Eigen::Vector3d tool_from_base(const DhModel& model, Tool tool, const JointAngles& q,
                               const Eigen::Vector3d& p_base);

// --- FP: forward point projections -------------------------------------------

/// FP_{B,IMG}: the pixel of a base-frame point; nullopt when it is behind the camera.
std::optional<PixelProjection> project_to_image(const DhModel& model, const CameraModel& camera,
                                                const JointAngles& q, const Eigen::Vector3d& p_base);

/// FP_{B,DIST}: signed distance of the point along the EDM beam (z in the EDM
/// frame). Negative: the point is behind the EDM. It is the measured
/// distance only if the point lies on the beam (see edm_beam_offset).
double edm_beam_distance(const DhModel& model, const JointAngles& q, const Eigen::Vector3d& p_base);

/// FP_{B,PERPD}: the point's (x, y) in the EDM frame — its offset from the
/// beam axis, in metres. (0, 0) means the beam passes through it.
Eigen::Vector2d edm_beam_offset(const DhModel& model, const JointAngles& q, const Eigen::Vector3d& p_base);

// --- IP: inverse sensor projections ------------------------------------------

/// IP_{IMG,B}: the base-frame point at metric ray length μ along the view ray
/// of a pixel (eqn. 3.47), x_B = M_{B,CAM}·X_T(û, μ). (Table 3.2 prints
/// M_{B,CAM}⁻¹ here; the pose itself is what maps camera into base
/// coordinates, consistent with FT_{B,CAM} and eqn. 3.30.)
Eigen::Vector3d point_from_pixel(const DhModel& model, const CameraModel& camera, const JointAngles& q,
                                 const Eigen::Vector2d& pixel_px, double ray_length_m);

/// IP_{DIST,B}: the base-frame point of an EDM distance, M_{B,EDM}·[0 0 d 1]ᵀ
/// (eqns. 3.38, 3.39; Table 3.2 again prints the inverse).
Eigen::Vector3d point_from_distance(const DhModel& model, const JointAngles& q, double distance_m);

// --- IK: inverse kinematics --------------------------------------------------

enum class IkStatus {
  kConverged,       ///< the ray passes through the target within tolerance
  kTargetAtOrigin,  ///< target closer than min_target_distance_m to the ray origin: no direction
  kUnreachable,     ///< the solver settled on a nonzero miss distance: no ray of this chain hits the target
  kNoConvergence,   ///< iteration cap reached while still improving
  kInvalidInput,    ///< non-finite target or pixel, or options out of range
};

/// Stable identifier for logs and protocol errors ("converged", "target_at_origin", …).
std::string_view to_string(IkStatus status);

/// Face I: θ ∈ [0, π]; face II: θ ∈ (π, 2π) — the telescope transited.
enum class Face { kOne, kTwo };

struct IkOptions {
  /// Start of the iteration. Without one: the spherical model's answer
  /// (eqn. 4.8) if the chain's ray there points within 15° of the target,
  /// else the best cell of a 15° grid over the requested face.
  std::optional<JointAngles> initial_guess;
  Face face = Face::kOne;
  /// Bound on Levenberg–Marquardt iterations (each at most ~25 model
  /// evaluations). Reachable targets take ≤ 8 from either seed; the cap
  /// only bites on ill-conditioned misses (e.g. the nadir of a device whose
  /// beam cannot reach it).
  int max_iterations = 100;
  /// Converged when the target's distance from the ray is at most this.
  /// 1e-10 m stays above double rounding for targets out to ~100 km.
  double residual_tolerance_m = 1e-10;
  /// Below this distance from the ray origin the direction to the target is
  /// meaningless (no EDM measures under decimetres).
  double min_target_distance_m = 1e-3;
};

/// Outcome of an IK solve. joints and distance_m are meaningful only when
/// status == kConverged; residual_m (the miss distance where the solver
/// stopped, an upper bound on the closest approach) and iterations are also
/// reported on failures, for diagnosis. The solution lies in the requested
/// face unless the chain has none there (a non-ideal device within its
/// offsets of the zenith may only reach it with θ just past 0).
struct IkResult {
  IkStatus status = IkStatus::kInvalidInput;
  JointAngles joints;       ///< φ in [0, 2π), θ in [0, 2π)
  double distance_m = 0.0;  ///< along the ray from its origin to the target (EDM: slope distance)
  double residual_m = 0.0;  ///< the target's distance from the ray
  int iterations = 0;
  bool ok() const { return status == IkStatus::kConverged; }
};

/// IK_EDM in closed form for spherical_dh_model(): F of eqn. 4.8 through the
/// one converter (polar_from_xyz), so φ = Hz ∈ [0, 2π), θ = V; face II by
/// eqn. 4.4's symmetry (Hz ± π, 2π − V). On the standing axis φ = 0 (any φ
/// aims there). Only kConverged or kTargetAtOrigin (or kInvalidInput).
IkResult ik_edm_spherical(const Eigen::Vector3d& p_base, Face face = Face::kOne,
                          double min_target_distance_m = IkOptions{}.min_target_distance_m);

/// IK_EDM for any DhModel (Table 3.2): the joint values that put the target on
/// the EDM beam in front of the EDM, i.e. FP_{B,PERPD} = 0 and FP_{B,DIST} > 0.
/// Levenberg–Marquardt on (φ, θ) with the analytic Jacobian of the beam offset.
IkResult ik_edm(const DhModel& model, const Eigen::Vector3d& p_base, const IkOptions& options = {});

/// IK_CAM (Table 3.2): the joint values at which the target appears at a given
/// pixel (for the principal point: camera.principal_point_px()). Solved as
/// "target on the pixel's view ray", equivalent at the solution to the
/// thesis' pixel residual; residual_m is the target's distance from that ray
/// and distance_m the ray length μ to it.
IkResult ik_camera(const DhModel& model, const CameraModel& camera, const Eigen::Vector3d& p_base,
                   const Eigen::Vector2d& pixel_px, const IkOptions& options = {});

}  // namespace tachy::geometry
