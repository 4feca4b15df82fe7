// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_refinement.hpp"

#include <unsupported/Eigen/AutoDiff>
#include <unsupported/Eigen/LevenbergMarquardt>

#include <Eigen/SVD>

#include <array>
#include <cmath>
#include <fmt/format.h>

#include "tachy/geometry/angles.hpp"

namespace tachy::core {

namespace ix = calibration_index;
using geometry::FitErrc;
using geometry::FitError;
using geometry::FitResult;

namespace {

constexpr int kN = kCalibrationParameterCount;
using Jet = Eigen::AutoDiffScalar<Eigen::Matrix<double, kN, 1>>;
using JacobianMatrix = Eigen::Matrix<double, Eigen::Dynamic, kN>;

/// Rank-test priority (see the header): the transforms first, then the DH
/// parameters that are not pure gauge, then those that usually are.
constexpr std::array<int, kN> kPriority{
    ix::kBaseRotation, ix::kBaseRotation + 1, ix::kBaseRotation + 2, ix::kBaseTranslation, ix::kBaseTranslation + 1,
    ix::kBaseTranslation + 2, ix::kCameraRotation, ix::kCameraRotation + 1, ix::kCameraRotation + 2,
    ix::kCameraTranslation, ix::kCameraTranslation + 1, ix::kCameraTranslation + 2, ix::kEdmRotation,
    ix::kEdmRotation + 1, ix::kEdmRotation + 2, ix::kEdmTranslation, ix::kEdmTranslation + 1,
    ix::kEdmTranslation + 2, ix::kLink1 + ix::kAlpha, ix::kLink1 + ix::kA, ix::kLink2 + ix::kAlpha,
    ix::kLink2 + ix::kA, ix::kLink1 + ix::kGammaOffset, ix::kLink1 + ix::kD, ix::kLink2 + ix::kGammaOffset,
    ix::kLink2 + ix::kD};

constexpr int kResidualsPerSample = 6 * 3;

/// Residuals (measured − predicted, method B points) and their Jacobian.
class Residuals {
 public:
  Residuals(const CalibrationParameters& reference, const geometry::CameraModel& camera,
            std::span<const CalibrationSample> samples)
      : reference_(reference), constants_(calibration_detail::camera_constants(camera)) {
    for (const auto& s : samples) {
      joints_.push_back(s.q);
      measured_.push_back(measured_points(s));
    }
  }

  int count() const { return kResidualsPerSample * static_cast<int>(joints_.size()); }

  Eigen::VectorXd values(const CalibrationVector& p) const {
    Eigen::VectorXd r(count());
    for (std::size_t k = 0; k < joints_.size(); ++k) {
      const auto predicted = calibration_detail::predict<double>(reference_, p, constants_, joints_[k]);
      for (std::size_t i = 0; i < 6; ++i) {
        r.segment<3>(static_cast<Eigen::Index>(kResidualsPerSample * k + 3 * i)) = measured_[k][i] - predicted[i];
      }
    }
    return r;
  }

  /// ∂r/∂p, m × 26, by forward-mode automatic differentiation.
  JacobianMatrix jacobian(const CalibrationVector& p) const {
    Eigen::Matrix<Jet, kN, 1> jets;
    for (int i = 0; i < kN; ++i) jets[i] = Jet(p[i], kN, i);
    JacobianMatrix J(count(), kN);
    for (std::size_t k = 0; k < joints_.size(); ++k) {
      const auto predicted = calibration_detail::predict<Jet>(reference_, jets, constants_, joints_[k]);
      for (std::size_t i = 0; i < 6; ++i) {
        for (int c = 0; c < 3; ++c) {
          const auto row = static_cast<Eigen::Index>(kResidualsPerSample * k + 3 * i) + c;
          J.row(row) = -predicted[i][c].derivatives().transpose();
        }
      }
    }
    return J;
  }

 private:
  CalibrationParameters reference_;
  calibration_detail::CameraConstants constants_;
  std::vector<geometry::JointAngles> joints_;
  std::vector<SamplePoints> measured_;
};

Identifiability rank_test(const JacobianMatrix& J, double tolerance) {
  Identifiability out;
  std::vector<Eigen::VectorXd> basis;  // orthonormal basis of the kept columns
  for (int index : kPriority) {
    Eigen::VectorXd v = J.col(index);
    const double norm = v.norm();
    bool independent = norm > 0.0;
    if (independent) {
      v /= norm;
      // Modified Gram–Schmidt, twice: one pass loses orthogonality for
      // nearly dependent columns, exactly the ones this test is about.
      for (int pass = 0; pass < 2; ++pass) {
        for (const auto& b : basis) v -= b.dot(v) * b;
      }
      independent = v.norm() > tolerance;
    }
    if (independent) {
      basis.push_back(v.normalized());
      out.free.push_back(index);
    } else {
      out.redundant.push_back(index);
    }
  }
  out.rank = static_cast<int>(out.free.size());
  return out;
}

/// The solver's variables: the free parameters, translations through
/// t = t_max·tanh(s) so that every iterate keeps the bounds of eqn. 4.10.
class Chart {
 public:
  Chart(const CalibrationVector& start, std::vector<int> free, double bound_m)
      : start_(start), free_(std::move(free)), bound_m_(bound_m) {}

  int size() const { return static_cast<int>(free_.size()); }

  Eigen::VectorXd to_solver(const CalibrationVector& p) const {
    Eigen::VectorXd x(size());
    for (int k = 0; k < size(); ++k) {
      const int i = free_[static_cast<std::size_t>(k)];
      x[k] = is_translation_parameter(i) ? std::atanh(p[i] / bound_m_) : p[i];
    }
    return x;
  }

  CalibrationVector to_parameters(const Eigen::VectorXd& x) const {
    CalibrationVector p = start_;
    for (int k = 0; k < size(); ++k) {
      const int i = free_[static_cast<std::size_t>(k)];
      p[i] = is_translation_parameter(i) ? bound_m_ * std::tanh(x[k]) : x[k];
    }
    return p;
  }

  /// ∂p_free/∂x, diagonal.
  Eigen::VectorXd derivative(const Eigen::VectorXd& x) const {
    Eigen::VectorXd d(size());
    for (int k = 0; k < size(); ++k) {
      const int i = free_[static_cast<std::size_t>(k)];
      const double t = std::tanh(x[k]);
      d[k] = is_translation_parameter(i) ? bound_m_ * (1.0 - t * t) : 1.0;
    }
    return d;
  }

  const std::vector<int>& free() const { return free_; }

 private:
  CalibrationVector start_;
  std::vector<int> free_;
  double bound_m_;
};

struct LmFunctor : Eigen::DenseFunctor<double> {
  LmFunctor(const Residuals& residuals, const Chart& chart)
      : Eigen::DenseFunctor<double>(chart.size(), residuals.count()), residuals_(residuals), chart_(chart) {}

  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& fvec) const {
    fvec = residuals_.values(chart_.to_parameters(x));
    return 0;
  }

  int df(const Eigen::VectorXd& x, Eigen::MatrixXd& fjac) const {
    const JacobianMatrix J = residuals_.jacobian(chart_.to_parameters(x));
    const Eigen::VectorXd d = chart_.derivative(x);
    fjac.resize(J.rows(), chart_.size());
    for (int k = 0; k < chart_.size(); ++k) fjac.col(k) = J.col(chart_.free()[static_cast<std::size_t>(k)]) * d[k];
    return 0;
  }

  const Residuals& residuals_;
  const Chart& chart_;
};

std::string status_name(Eigen::LevenbergMarquardtSpace::Status s) {
  using namespace Eigen::LevenbergMarquardtSpace;
  switch (s) {
    case RelativeReductionTooSmall: return "relative_reduction_too_small";
    case RelativeErrorTooSmall: return "relative_error_too_small";
    case RelativeErrorAndReductionTooSmall: return "relative_error_and_reduction_too_small";
    case CosinusTooSmall: return "gradient_orthogonal";
    case TooManyFunctionEvaluation: return "too_many_function_evaluations";
    case FtolTooSmall: return "ftol_too_small";
    case XtolTooSmall: return "xtol_too_small";
    case GtolTooSmall: return "gtol_too_small";
    case ImproperInputParameters: return "improper_input_parameters";
    default: return "not_started";
  }
}

/// σ₀² (JᵀJ)⁻¹ over the free columns of the residuals' Jacobian at `at`
/// (calibration_covariance.hpp). The columns are scaled to unit length
/// first: they mix radians and metres, and the SVD's rank decision and
/// rounding are then relative to each column's own size.
std::optional<ParameterCovariance> a_posteriori_covariance(const Residuals& residuals, const CalibrationVector& at,
                                                           const std::vector<int>& free) {
  const auto n = static_cast<Eigen::Index>(free.size());
  const Eigen::Index m = residuals.count();
  if (n == 0 || m <= n) return std::nullopt;
  const JacobianMatrix J = residuals.jacobian(at);
  Eigen::MatrixXd scaled(m, n);
  Eigen::VectorXd scale(n);
  for (Eigen::Index k = 0; k < n; ++k) {
    const Eigen::VectorXd column = J.col(free[static_cast<std::size_t>(k)]);
    scale[k] = column.norm();
    if (!(scale[k] > 0.0)) return std::nullopt;
    scaled.col(k) = column / scale[k];
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(scaled, Eigen::ComputeThinV);
  const Eigen::VectorXd& singular = svd.singularValues();
  if (!(singular[n - 1] > singular[0] * 1e-12)) return std::nullopt;
  const Eigen::MatrixXd V = svd.matrixV();
  const Eigen::MatrixXd inverse_normal = V * singular.array().square().inverse().matrix().asDiagonal() * V.transpose();
  ParameterCovariance out;
  out.parameters = free;
  out.degrees_of_freedom = static_cast<int>(m - n);
  const double sigma0_squared = residuals.values(at).squaredNorm() / static_cast<double>(out.degrees_of_freedom);
  out.sigma0_m = std::sqrt(sigma0_squared);
  const Eigen::VectorXd inverse_scale = scale.array().inverse();
  out.matrix = sigma0_squared * inverse_scale.asDiagonal() * inverse_normal * inverse_scale.asDiagonal();
  out.matrix = 0.5 * (out.matrix + out.matrix.transpose()).eval();
  return out;
}

double rms(const Eigen::VectorXd& r) { return r.size() == 0 ? 0.0 : std::sqrt(r.squaredNorm() / static_cast<double>(r.size())); }

}  // namespace

std::vector<std::string> Identifiability::redundant_names() const {
  std::vector<std::string> out;
  for (int i : redundant) out.emplace_back(calibration_parameter_name(i));
  return out;
}

Identifiability analyse_identifiability(const CalibrationParameters& parameters, const geometry::CameraModel& camera,
                                        std::span<const CalibrationSample> samples, double rank_tolerance) {
  const Residuals residuals(parameters, camera, samples);
  return rank_test(residuals.jacobian(parameters.p), rank_tolerance);
}

FitResult<RefinementResult> refine_model(const geometry::DhModel& start, const geometry::CameraModel& camera,
                                         std::span<const CalibrationSample> samples,
                                         const RefinementOptions& options) {
  if (samples.empty()) return FitError{FitErrc::kEmptyInput, "refine_model: no samples"};
  if (!(options.translation_bound_m > 0.0) || !std::isfinite(options.translation_bound_m)) {
    return FitError{FitErrc::kInvalidArgument, "refine_model: the translation bound must be a positive length"};
  }
  const CalibrationParameters reference = parameters_from_model(start);
  for (int i = 0; i < kN; ++i) {
    if (is_translation_parameter(i) && !(std::abs(reference.p[i]) < options.translation_bound_m)) {
      return FitError{FitErrc::kInvalidArgument,
                      fmt::format("refine_model: start value of {} = {:.6g} m is outside the bound ±{:.6g} m of "
                                  "eqn. 4.10",
                                  calibration_parameter_name(i), reference.p[i], options.translation_bound_m)};
    }
  }
  const Residuals residuals(reference, camera, samples);
  RefinementResult out{start, rank_test(residuals.jacobian(reference.p), options.rank_tolerance),
                       0,     0,
                       {},    false,
                       0.0,   0.0,
                       {},    std::nullopt};
  out.initial_rms_m = rms(residuals.values(reference.p));

  const Chart chart(reference.p, out.identifiability.free, options.translation_bound_m);
  LmFunctor functor(residuals, chart);
  Eigen::LevenbergMarquardt<LmFunctor> lm(functor);
  lm.setMaxfev(options.max_function_evaluations);
  // Tight tolerances: noise-free data should converge to rounding, and the
  // problem is small enough that the extra iterations cost microseconds.
  lm.setFtol(1e-15);
  lm.setXtol(1e-15);
  Eigen::VectorXd x = chart.to_solver(reference.p);
  const auto status = lm.minimize(x);
  out.status = status_name(status);
  out.converged = status != Eigen::LevenbergMarquardtSpace::TooManyFunctionEvaluation &&
                  status != Eigen::LevenbergMarquardtSpace::ImproperInputParameters;
  out.iterations = static_cast<int>(lm.iterations());
  out.function_evaluations = static_cast<int>(lm.nfev());

  CalibrationParameters refined = reference;
  refined.p = chart.to_parameters(x);
  out.final_rms_m = rms(residuals.values(refined.p));
  for (int i : out.identifiability.free) {
    if (is_translation_parameter(i) && std::abs(refined.p[i]) > 0.99 * options.translation_bound_m) {
      out.at_bound.push_back(i);
    }
  }
  // The DH angles as the thesis reports them (footnote 3 of sec. 4.6 maps to
  // [0, 2π); we keep [−π, π) like every other angle here).
  for (int link : {ix::kLink1, ix::kLink2}) {
    for (int k : {ix::kAlpha, ix::kGammaOffset}) refined.p[link + k] = geometry::wrap_pi(refined.p[link + k]);
  }
  out.model = model_from_parameters(refined);
  // In the refined model's own chart (rotations local about its own), so
  // that the covariance stored beside the chain needs nothing else.
  const CalibrationParameters at_model = parameters_from_model(out.model);
  out.covariance = a_posteriori_covariance(Residuals(at_model, camera, samples), at_model.p, out.identifiability.free);
  return out;
}

}  // namespace tachy::core
