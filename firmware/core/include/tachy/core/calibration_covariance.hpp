// SPDX-License-Identifier: Apache-2.0
// The instrument model's own uncertainty: the a-posteriori covariance of the
// parameters calibrate.dh refined, and what it puts into a corrected point.
//
// The covariance is Σ_p = σ₀² (JᵀJ)⁻¹ of the least-squares refinement
// (calibration_refinement.hpp), with J the Jacobian of its residuals at the
// refined model over the parameters it estimated, and σ₀² = rᵀr / (m − n)
// from its m residual coordinates and n estimated parameters. Held fixed, so
// not in Σ_p: the parameters the rank test found unidentifiable (they stay
// at their start values and move nothing the samples can see), and the
// camera intrinsics (the instrument's description, not estimated). The
// residuals are taken as independent and of one variance, as the
// unit-weight refinement takes them; docs/results.md checks how well the
// stated σ then covers the true errors of corrected points.
//
// The chart: the model's own, parameters_from_model(model) — rotations are
// the local angles r of calibration_model.hpp about the model's rotations
// (zero at the model), the DH parameters and translations as they are. So the
// covariance stored beside a chain needs nothing but that chain.
//
// A point corrected by the chain carries J_p Σ_p J_pᵀ besides its reading's
// own covariance, J_p = ∂ point / ∂ p at the reading (exact, by automatic
// differentiation of the chain's IP_DIST, eqn. 3.38).
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

struct ParameterCovariance {
  /// The estimated parameters (calibration_index), in the order of the
  /// matrix' rows and columns.
  std::vector<int> parameters;
  /// n × n, units of the parameters (rad, m) squared and mixed.
  Eigen::MatrixXd matrix;
  double sigma0_m = 0.0;       ///< a-posteriori σ of one residual coordinate
  int degrees_of_freedom = 0;  ///< m − n
};

/// Relative asymmetry, and negative eigenvalue relative to the largest,
/// that rounding in computing and writing a covariance can leave; more is
/// damage.
inline constexpr double kCovarianceRoundingTolerance = 1e-9;

/// Why a covariance is not one (the field named), or nullopt: parameter
/// indices valid and distinct, a square matrix of their count, finite,
/// symmetric and positive semi-definite within kCovarianceRoundingTolerance,
/// σ₀ finite and ≥ 0, degrees of freedom ≥ 1.
std::optional<std::string> check_parameter_covariance(const ParameterCovariance& covariance);

/// The index of a parameter by its calibration_parameter_name.
std::optional<int> calibration_parameter_index(std::string_view name);

/// {parameters: [names], matrix: [[n] × n], sigma0_m, degrees_of_freedom}:
/// calibrate.dh's refinement.covariance and the model document's covariance.
nlohmann::json parameter_covariance_json(const ParameterCovariance& covariance);
/// Read back and checked (check_parameter_covariance), or why not, the
/// field named ("covariance.matrix[2][5] is not a finite number").
std::variant<ParameterCovariance, std::string> parameter_covariance_from_json(const nlohmann::json& json);

/// J_p Σ_p J_pᵀ of the point the chain gives a reading (m²); precondition:
/// check_parameter_covariance passes.
Eigen::Matrix3d model_point_covariance(const geometry::DhModel& chain, const ParameterCovariance& covariance,
                                       const geometry::Polar& reading);

}  // namespace tachy::core
