// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_covariance.hpp"

#include <unsupported/Eigen/AutoDiff>

#include <fmt/format.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <set>

#include "tachy/core/calibration_model.hpp"

namespace tachy::core {

namespace {
constexpr int kN = kCalibrationParameterCount;
using Jet = Eigen::AutoDiffScalar<Eigen::Matrix<double, kN, 1>>;
}  // namespace

std::optional<int> calibration_parameter_index(std::string_view name) {
  for (int i = 0; i < kN; ++i) {
    if (calibration_parameter_name(i) == name) return i;
  }
  return std::nullopt;
}

std::optional<std::string> check_parameter_covariance(const ParameterCovariance& c) {
  const auto n = static_cast<Eigen::Index>(c.parameters.size());
  if (n == 0) return std::string("covariance.parameters is empty");
  std::set<int> seen;
  for (int i : c.parameters) {
    if (i < 0 || i >= kN) return fmt::format("covariance.parameters has an unknown parameter index {}", i);
    if (!seen.insert(i).second) {
      return fmt::format("covariance.parameters names {} twice", calibration_parameter_name(i));
    }
  }
  if (c.matrix.rows() != n || c.matrix.cols() != n) {
    return fmt::format("covariance.matrix is {} × {}, not {} × {} as its {} parameters", c.matrix.rows(),
                       c.matrix.cols(), n, n, n);
  }
  if (!c.matrix.allFinite()) return std::string("covariance.matrix has a number that is not finite");
  if (!std::isfinite(c.sigma0_m) || c.sigma0_m < 0.0) {
    return std::string("covariance.sigma0_m is not a finite length ≥ 0");
  }
  if (c.degrees_of_freedom < 1) return std::string("covariance.degrees_of_freedom is not at least 1");
  // Relative to the diagonal: the matrix mixes rad² and m², so compare each
  // entry with the geometric mean of its two variances.
  const Eigen::VectorXd diagonal = c.matrix.diagonal();
  if ((diagonal.array() < 0.0).any()) return std::string("covariance.matrix has a negative variance");
  for (Eigen::Index r = 0; r < n; ++r) {
    for (Eigen::Index k = r + 1; k < n; ++k) {
      const double scale = std::sqrt(diagonal[r] * diagonal[k]);
      if (std::abs(c.matrix(r, k) - c.matrix(k, r)) > kCovarianceRoundingTolerance * scale) {
        return fmt::format("covariance.matrix is not symmetric ([{}][{}] ≠ [{}][{}])", r, k, k, r);
      }
    }
  }
  // Positive semi-definite in the correlation form (unit diagonal), where
  // rounding is relative to 1 whatever the units.
  const Eigen::VectorXd inverse_sigma =
      diagonal.array().sqrt().unaryExpr([](double s) { return s > 0.0 ? 1.0 / s : 0.0; });
  const Eigen::MatrixXd correlation = inverse_sigma.asDiagonal() * c.matrix * inverse_sigma.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (correlation + correlation.transpose()),
                                                             Eigen::EigenvaluesOnly);
  if (eigen.info() != Eigen::Success) return std::string("covariance.matrix has no eigen decomposition");
  const double largest = std::max(1.0, eigen.eigenvalues().maxCoeff());
  if (eigen.eigenvalues().minCoeff() < -kCovarianceRoundingTolerance * largest) {
    return fmt::format("covariance.matrix is not positive semi-definite (a correlation eigenvalue of {:.3g})",
                       eigen.eigenvalues().minCoeff());
  }
  return std::nullopt;
}

nlohmann::json parameter_covariance_json(const ParameterCovariance& c) {
  nlohmann::json names = nlohmann::json::array();
  for (int i : c.parameters) names.push_back(std::string(calibration_parameter_name(i)));
  nlohmann::json rows = nlohmann::json::array();
  for (Eigen::Index r = 0; r < c.matrix.rows(); ++r) {
    nlohmann::json row = nlohmann::json::array();
    for (Eigen::Index k = 0; k < c.matrix.cols(); ++k) row.push_back(c.matrix(r, k));
    rows.push_back(std::move(row));
  }
  return {{"parameters", std::move(names)},
          {"matrix", std::move(rows)},
          {"sigma0_m", c.sigma0_m},
          {"degrees_of_freedom", c.degrees_of_freedom}};
}

std::variant<ParameterCovariance, std::string> parameter_covariance_from_json(const nlohmann::json& json) {
  if (!json.is_object())
    return std::string("covariance is not an object {parameters, matrix, sigma0_m, degrees_of_freedom}");
  for (const char* key : {"parameters", "matrix", "sigma0_m", "degrees_of_freedom"}) {
    if (!json.contains(key)) return fmt::format("covariance.{} is missing", key);
  }
  ParameterCovariance out;
  const auto& names = json["parameters"];
  if (!names.is_array()) return std::string("covariance.parameters is not an array of parameter names");
  for (std::size_t i = 0; i < names.size(); ++i) {
    const auto index = names[i].is_string() ? calibration_parameter_index(names[i].get<std::string>()) : std::nullopt;
    if (!index) return fmt::format("covariance.parameters[{}] is not a parameter name (\"base.r_x\", …)", i);
    out.parameters.push_back(*index);
  }
  const auto& rows = json["matrix"];
  const std::size_t n = out.parameters.size();
  if (!rows.is_array() || rows.size() != n) {
    return fmt::format("covariance.matrix is not an array of {} rows, one per parameter", n);
  }
  out.matrix.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t r = 0; r < n; ++r) {
    if (!rows[r].is_array() || rows[r].size() != n) {
      return fmt::format("covariance.matrix[{}] is not an array of {} numbers", r, n);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const auto& value = rows[r][k];
      if (!value.is_number() || !std::isfinite(value.get<double>())) {
        return fmt::format("covariance.matrix[{}][{}] is not a finite number", r, k);
      }
      out.matrix(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(k)) = value.get<double>();
    }
  }
  if (!json["sigma0_m"].is_number()) return std::string("covariance.sigma0_m is not a number");
  out.sigma0_m = json["sigma0_m"].get<double>();
  if (!json["degrees_of_freedom"].is_number_integer()) {
    return std::string("covariance.degrees_of_freedom is not an integer");
  }
  const auto dof = json["degrees_of_freedom"].get<std::int64_t>();
  if (dof < 1 || dof > std::numeric_limits<int>::max()) {
    return std::string("covariance.degrees_of_freedom is not at least 1");
  }
  out.degrees_of_freedom = static_cast<int>(dof);
  if (auto error = check_parameter_covariance(out)) return *error;
  return out;
}

Eigen::Matrix3d model_point_covariance(const geometry::DhModel& chain, const ParameterCovariance& covariance,
                                       const geometry::Polar& reading) {
  const CalibrationParameters at = parameters_from_model(chain);
  Eigen::Matrix<Jet, kN, 1> jets;
  for (int i = 0; i < kN; ++i) jets[i] = Jet(at.p[i], kN, i);
  const auto point = calibration_detail::edm_point<Jet>(at, jets, {reading.hz_rad, reading.v_rad}, reading.distance_m);
  const auto n = static_cast<Eigen::Index>(covariance.parameters.size());
  Eigen::Matrix<double, 3, Eigen::Dynamic> J(3, n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const int index = covariance.parameters[static_cast<std::size_t>(k)];
    for (int c = 0; c < 3; ++c) J(c, k) = point[c].derivatives()[index];
  }
  const Eigen::Matrix3d out = J * covariance.matrix * J.transpose();
  return 0.5 * (out + out.transpose());
}

}  // namespace tachy::core
