// SPDX-License-Identifier: Apache-2.0
// The corner estimators of thesis 5.1 as pure functions of the readings, and
// their GUM first-order uncertainty (JCGM 100:2008, 5.1.2: u²(y) = J·Σ·Jᵀ).
//
// The uncertainty is propagated numerically: the very estimator that gives
// the corner is re-evaluated with each input reading (Hz, V, d of every
// support shot, Hz and V of the target ray) moved by ±h, a central difference
// (h = 1e-7 rad, 1e-6 m: truncation error O(h²) is far below 1e-12 m on these
// smooth fits, rounding about ε·10 m / h ≈ 2e-8 of the result). The inlier set
// is held fixed, as GUM's linearisation about the estimate requires.
#pragma once

#include <Eigen/Core>
#include <span>
#include <variant>
#include <vector>

#include "tachy/core/corner_method.hpp"

namespace tachy::core {

/// The mathematical model behind each method.
enum class CornerModel {
  measured_point,  ///< direct, nearby: G(Hz, V, d) of the one shot (eqn. 4.4)
  /// nearby with probes: the view ray against the plane through the nearby
  /// shot (readings[0]) parallel to the probes' plane (readings[1..3]) — the
  /// nearby point moved back to the corner along the face, so that the
  /// offset of the nearby method (thesis 5.1.1) is corrected, not stated.
  point_on_face,
  support_point,   ///< eqn. 5.2: G(Hz_target, V_target, d_support)
  line,            ///< eqns. 5.3–5.7 + the point of the view ray closest to the line (5.1.3.3)
  plane,           ///< eqns. 5.3–5.6 (N ≥ 3 form) + ray–plane intersection, eqns. 5.11–5.12
};

CornerModel corner_model(CornerMethod method);

/// The corner from the target direction and the readings (one for the point
/// models, ≥ 2 for a line, ≥ 3 for a plane). Failures: "degenerate_geometry"
/// (coincident or collinear points, a ray parallel to the line or plane, an
/// intersection behind the instrument), "invalid_options" (wrong count).
std::variant<Eigen::Vector3d, CornerFailure> evaluate_corner(CornerModel model, const Direction& target,
                                                             std::span<const CornerObservation> readings);

struct CornerEstimate {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  double sigma_m = 0.0;              ///< sqrt(trace(covariance))
  std::vector<double> residuals_m;   ///< line: distances ≥ 0; plane: signed; else empty
  double rms_residual_m = 0.0;
};

/// evaluate_corner plus its covariance and residuals.
std::variant<CornerEstimate, CornerFailure> estimate_corner(CornerModel model, const Direction& target,
                                                            std::span<const CornerObservation> readings,
                                                            const SensorUncertainty& sensor,
                                                            double target_sigma_rad);

/// The systematic error of eqn. 5.2 (thesis fig. 5.4): the support point
/// method gives the corner the support shot's distance, but on a face seen
/// obliquely the corner's own distance differs — by 1.25 mm for a support
/// shot 2.5 mm from the corner at 0.25π, twice the n2 EDM noise. Estimated
/// from the plane through the probe shots (≥ 3 readings on the face around
/// the corner): b = (t_s − t_t)·r̂_t, where t_s and t_t are the ranges along
/// the support shot's and the corner's rays to that plane, r̂_t the corner's
/// ray. The result of eqn. 5.2 lies at the true corner + b (+ noise), metres,
/// instrument frame. Failures as evaluate_corner's plane model.
std::variant<Eigen::Vector3d, CornerFailure> support_point_bias(const Direction& target,
                                                                const CornerObservation& support,
                                                                std::span<const CornerObservation> probes);

/// Adds a known, uncorrected systematic displacement b of the estimate as a
/// Type B component (JCGM 100:2008, 4.3; F.2.4.5): C += b·bᵀ, so that C is the
/// second moment of the error about the true value and sigma_m =
/// sqrt(trace C) stays the RMS length of the error, bias included.
void add_systematic(CornerEstimate& estimate, const Eigen::Vector3d& bias_m);

/// Readings → instrument-frame points (eqn. 4.4).
std::vector<Eigen::Vector3d> points_of(std::span<const CornerObservation> readings);

}  // namespace tachy::core
