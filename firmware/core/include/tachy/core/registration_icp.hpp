// SPDX-License-Identifier: Apache-2.0
// Point-to-plane ICP against the CAD surfaces (thesis §6.1.7), robust.
//
// Each iteration: every measured point, moved into the CAD frame by the
// current pose, is paired with its closest point on the CAD mesh (BVH) and
// that triangle's normal; the residual is the signed point-to-plane distance
// r = n·(T·p − c). The update (a small rotation ω about the current station
// position and a translation δ; 4-DoF: ω about the vertical only) solves the
// weighted normal equations JᵀWJ·x = −JᵀW·r with J = [((q − s) × n)ᵀ, nᵀ].
//
// Robust loss (iteratively reweighted least squares): Tukey's biweight by
// default, w = (1 − (r/(c·σ))²)² for |r| < c·σ and 0 beyond, c = 4.685 (95 %
// efficiency for normal errors); Huber (w = min(1, k·σ/|r|), k = 1.345) on
// request. σ is re-estimated each iteration as 1.4826·MAD of the residuals,
// floored at min_scale_m so that noise-free data do not shrink it to zero, and
// at start_scale_m·2⁻ⁱ in iteration i (graduated: a coarse pose off by
// centimetres gives large residuals on far walls; a MAD-based cut-off at once
// could drop a whole wall and leave a direction unconstrained).
// Tukey rejects gross outliers outright (a sample that went through a door the
// CAD lacks, a skirting board): weight 0 → counted as rejected.
// Pairs farther than max_correspondence_m are rejected before weighting.
//
// Convergence: the update is below translation_tol_m and rotation_tol_rad, or
// below relative_step_tol of its own a-posteriori σ (Mahalanobis length
// sqrt(xᵀ·JᵀWJ·x)/σ₀: with noisy data the robust weights can keep the update
// cycling at a level no further iteration could tell from noise), or
// max_iterations is reached (converged = false then).
//
// Covariance from the final normal equations: Σ = σ₀²·(JᵀWJ)⁻¹ with
// σ₀² = Σ wᵢrᵢ² / (Σ wᵢ − p), parameters (ω_x, ω_y, ω_z, t_x, t_y, t_z): the
// rotation (rad, CAD axes, about the station) and the station position (m).
// 4-DoF fills only ω_z and t; ω_x, ω_y rows and columns are zero.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "tachy/core/registration_cad.hpp"
#include "tachy/core/registration_types.hpp"

namespace tachy::core {

enum class RobustLoss { kTukey, kHuber, kLeastSquares };

std::string_view to_string(RobustLoss loss);
std::optional<RobustLoss> robust_loss_from_string(std::string_view text);

struct IcpOptions {
  PoseDof dof = PoseDof::k6;
  RobustLoss loss = RobustLoss::kTukey;
  double tukey_c = 4.685;
  double huber_k = 1.345;
  double min_scale_m = 0.5e-3;
  double start_scale_m = 0.02;
  double max_correspondence_m = 0.5;
  int max_iterations = 50;
  double translation_tol_m = 1e-8;
  double rotation_tol_rad = 1e-9;
  double relative_step_tol = 1e-3;
};

struct IcpSample {
  Eigen::Vector3d p_instrument = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_cad = Eigen::Vector3d::Zero();        ///< the measured point under the final pose
  Eigen::Vector3d closest_cad = Eigen::Vector3d::Zero();  ///< its CAD correspondence
  Eigen::Vector3d normal_cad = Eigen::Vector3d::Zero();   ///< the correspondence's unit normal (zero: none)
  double residual_m = 0.0;   ///< signed point-to-plane distance
  double weight = 0.0;       ///< final robust weight in [0, 1]
  bool rejected = false;     ///< weight 0 (outlier or no correspondence)
};

struct IcpResult {
  Eigen::Isometry3d T_cad_instrument = Eigen::Isometry3d::Identity();
  PoseDof dof = PoseDof::k6;
  int iterations = 0;
  bool converged = false;
  /// The last update in units of its a-posteriori σ (see Convergence).
  double last_step_sigmas = 0.0;
  std::vector<IcpSample> samples;  ///< input order
  std::size_t rejected = 0;
  double rms_m = 0.0;              ///< RMS residual of the samples not rejected
  double scale_m = 0.0;            ///< final robust σ
  double sigma0_m = 0.0;           ///< a-posteriori σ₀
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Vector3d position_sigma_m = Eigen::Vector3d::Zero();  ///< sqrt of the t diagonal
  Eigen::Vector3d rotation_sigma_rad = Eigen::Vector3d::Zero();  ///< sqrt of the ω diagonal
};

/// Errors: invalid_params (options, non-finite input), too_few_points (fewer
/// usable samples than parameters + 2), degenerate_geometry (the samples do
/// not constrain every parameter: the normal equations are singular; data
/// gives the eigenvalues).
RegistrationResult<IcpResult> refine_icp(const CadModel& cad, std::span<const Eigen::Vector3d> p_instrument,
                                         const Eigen::Isometry3d& T_initial, const IcpOptions& options = {});

/// {position_sigma_m:[…], rotation_sigma_rad:[…], heading_sigma_rad, covariance:[[…]×6]}.
nlohmann::json covariance_json(const IcpResult& r);

}  // namespace tachy::core
