// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/ransac.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <random>

#include "tachy/geometry/statistics.hpp"

namespace tachy::geometry {
namespace {

// A minimal-sample hypothesis: a point on the model and its unit direction
// (plane normal or line direction).
struct Hypothesis {
  Eigen::Vector3d point;
  Eigen::Vector3d axis;
};

struct PlaneModel {
  static constexpr std::size_t kSampleSize = 3;
  static constexpr const char* kName = "ransac_plane";
  using Fit = PlaneFit;

  static std::optional<Hypothesis> from_sample(const std::array<Eigen::Vector3d, 3>& p) {
    const Eigen::Vector3d e1 = p[1] - p[0];
    const Eigen::Vector3d e2 = p[2] - p[0];
    const Eigen::Vector3d n = e1.cross(e2);
    const double norm = n.norm();
    if (!(norm > kDegenerateSpreadRatio * e1.norm() * e2.norm())) return std::nullopt;
    return Hypothesis{p[0], n / norm};
  }
  static double distance_m(const Hypothesis& h, const Eigen::Vector3d& x) {
    return std::abs(h.axis.dot(x - h.point));
  }
  static FitResult<Fit> fit(std::span<const Eigen::Vector3d> points) { return fit_plane(points); }
  static Hypothesis hypothesis(const Fit& f) { return {f.plane.point, f.plane.normal}; }
  static double residual_m(const Fit& f, const Eigen::Vector3d& x) { return f.plane.signed_distance_m(x); }
  static std::optional<FitError> check_data(std::span<const Eigen::Vector3d> points) {
    auto axes = principal_axes(points, kName);
    if (!axes) return axes.error();
    const Eigen::Vector3d& s = axes->singular_values_m;
    if (s(1) <= kDegenerateSpreadRatio * s(0)) {
      return FitError{FitErrc::kCollinearPoints, "ransac_plane: all points are collinear, no plane is defined"};
    }
    return std::nullopt;
  }
};

struct LineModel {
  static constexpr std::size_t kSampleSize = 2;
  static constexpr const char* kName = "ransac_line";
  using Fit = LineFit;

  static std::optional<Hypothesis> from_sample(const std::array<Eigen::Vector3d, 2>& p) {
    const Eigen::Vector3d d = p[1] - p[0];
    const double norm = d.norm();
    const double scale = std::max(p[0].cwiseAbs().maxCoeff(), p[1].cwiseAbs().maxCoeff());
    if (!(norm > 16.0 * std::numeric_limits<double>::epsilon() * scale)) return std::nullopt;
    return Hypothesis{p[0], d / norm};
  }
  static double distance_m(const Hypothesis& h, const Eigen::Vector3d& x) {
    const Eigen::Vector3d w = x - h.point;
    return (w - h.axis.dot(w) * h.axis).norm();
  }
  static FitResult<Fit> fit(std::span<const Eigen::Vector3d> points) { return fit_line(points); }
  static Hypothesis hypothesis(const Fit& f) { return {f.line.point, f.line.direction}; }
  static double residual_m(const Fit& f, const Eigen::Vector3d& x) { return f.line.distance_m(x); }
  static std::optional<FitError> check_data(std::span<const Eigen::Vector3d> points) {
    auto axes = principal_axes(points, kName);
    if (!axes) return axes.error();
    return std::nullopt;
  }
};

std::optional<FitError> check_options(const RansacOptions& o, const char* name) {
  if (!(o.inlier_threshold_m > 0.0) || !std::isfinite(o.inlier_threshold_m)) {
    return FitError{FitErrc::kInvalidArgument,
                    fmt::format("{}: inlier threshold {} m must be positive and finite", name, o.inlier_threshold_m)};
  }
  if (!(o.confidence > 0.0 && o.confidence < 1.0)) {
    return FitError{FitErrc::kInvalidArgument, fmt::format("{}: confidence {} is outside (0, 1)", name, o.confidence)};
  }
  if (o.max_iterations == 0) {
    return FitError{FitErrc::kInvalidArgument, fmt::format("{}: max_iterations must be at least 1", name)};
  }
  return std::nullopt;
}

// Samples needed to draw one all-inlier sample with the given confidence.
std::size_t required_iterations(double inlier_ratio, std::size_t sample_size, double confidence,
                                std::size_t cap) {
  const double p_good = std::pow(inlier_ratio, static_cast<double>(sample_size));
  if (p_good >= 1.0) return 1;
  const double denominator = std::log1p(-p_good);  // log(1 − wˢ) < 0
  if (!(denominator < 0.0)) return cap;
  const double n = std::ceil(std::log1p(-confidence) / denominator);
  if (!(n < static_cast<double>(cap))) return cap;
  return std::max<std::size_t>(1, static_cast<std::size_t>(n));
}

template <class Model>
std::vector<std::size_t> classify(std::span<const Eigen::Vector3d> points, const Hypothesis& h, double threshold_m) {
  std::vector<std::size_t> inliers;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (Model::distance_m(h, points[i]) <= threshold_m) inliers.push_back(i);
  }
  return inliers;
}

template <class Model>
FitResult<typename Model::Fit> fit_subset(std::span<const Eigen::Vector3d> points,
                                          const std::vector<std::size_t>& indices) {
  std::vector<Eigen::Vector3d> subset;
  subset.reserve(indices.size());
  for (std::size_t i : indices) subset.push_back(points[i]);
  return Model::fit(subset);
}

template <class Model, class Out>
FitResult<Out> run_ransac(std::span<const Eigen::Vector3d> points, const RansacOptions& options) {
  constexpr std::size_t s = Model::kSampleSize;
  if (points.empty()) return FitError{FitErrc::kEmptyInput, fmt::format("{}: no points", Model::kName)};
  if (points.size() < s) {
    return FitError{FitErrc::kTooFewPoints,
                    fmt::format("{}: needs at least {} points, got {}", Model::kName, s, points.size())};
  }
  if (auto e = check_options(options, Model::kName)) return *e;
  if (auto e = Model::check_data(points)) return *e;

  std::mt19937_64 rng(options.seed);
  // 64-bit on every target (size_t is 32-bit on armhf), so a seed draws the
  // same samples on all platforms.
  std::uniform_int_distribution<std::uint64_t> pick(0, points.size() - 1);
  std::optional<Hypothesis> best;
  std::size_t best_count = 0;
  double best_ssq = std::numeric_limits<double>::infinity();
  std::size_t required = options.max_iterations;
  std::size_t iterations = 0;
  while (iterations < required) {
    ++iterations;
    std::array<std::size_t, s> idx{};
    for (std::size_t k = 0; k < s; ++k) {
      do {
        idx[k] = static_cast<std::size_t>(pick(rng));
      } while (std::find(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(k), idx[k]) !=
               idx.begin() + static_cast<std::ptrdiff_t>(k));
    }
    std::array<Eigen::Vector3d, s> sample;
    for (std::size_t k = 0; k < s; ++k) sample[k] = points[idx[k]];
    const auto h = Model::from_sample(sample);
    if (!h) continue;  // degenerate sample: counts against the cap, scores nothing
    std::size_t count = 0;
    double ssq = 0.0;
    for (const auto& p : points) {
      const double d = Model::distance_m(*h, p);
      if (d <= options.inlier_threshold_m) {
        ++count;
        ssq += d * d;
      }
    }
    // More support wins; equal support goes to the tighter model.
    if (count > best_count || (count == best_count && ssq < best_ssq)) {
      best = h;
      best_count = count;
      best_ssq = ssq;
      const double ratio = static_cast<double>(count) / static_cast<double>(points.size());
      required = std::min(options.max_iterations,
                          std::max(iterations, required_iterations(ratio, s, options.confidence,
                                                                   options.max_iterations)));
    }
  }
  if (!best || best_count < s) {
    return FitError{FitErrc::kNoConsensus,
                    fmt::format("{}: no model is supported by {} points within {} m after {} samples",
                                Model::kName, s, options.inlier_threshold_m, iterations)};
  }

  // Local optimisation: least squares on the consensus, re-classify, repeat.
  std::vector<std::size_t> inliers = classify<Model>(points, *best, options.inlier_threshold_m);
  auto fit = fit_subset<Model>(points, inliers);
  if (!fit) {
    return FitError{FitErrc::kNoConsensus,
                    fmt::format("{}: the {} inliers are degenerate ({})", Model::kName, inliers.size(),
                                fit.error().message)};
  }
  for (std::size_t r = 0; r < options.max_refinements; ++r) {
    std::vector<std::size_t> next = classify<Model>(points, Model::hypothesis(*fit), options.inlier_threshold_m);
    if (next == inliers || next.size() < s) break;
    auto next_fit = fit_subset<Model>(points, next);
    if (!next_fit) break;
    inliers = std::move(next);
    fit = std::move(next_fit);
  }

  Out out;
  out.fit = std::move(fit).value();
  out.inliers = std::move(inliers);
  out.iterations = iterations;
  out.residuals_m.reserve(points.size());
  for (const auto& p : points) out.residuals_m.push_back(Model::residual_m(out.fit, p));
  return out;
}

}  // namespace

FitResult<RansacPlane> ransac_plane(std::span<const Eigen::Vector3d> points, const RansacOptions& options) {
  return run_ransac<PlaneModel, RansacPlane>(points, options);
}

FitResult<RansacLine> ransac_line(std::span<const Eigen::Vector3d> points, const RansacOptions& options) {
  return run_ransac<LineModel, RansacLine>(points, options);
}

FitResult<MadRejection> reject_outliers_mad(std::span<const double> values, double k) {
  if (!(k > 0.0) || !std::isfinite(k)) {
    return FitError{FitErrc::kInvalidArgument, fmt::format("reject_outliers_mad: k = {} must be positive", k)};
  }
  auto med = median(values);
  if (!med) return med.error();
  auto mad = median_absolute_deviation(values);
  if (!mad) return mad.error();
  MadRejection out;
  out.median = *med;
  out.mad = *mad;
  out.sigma = kMadToSigma * out.mad;
  out.threshold = k * out.sigma;
  for (std::size_t i = 0; i < values.size(); ++i) {
    (std::abs(values[i] - out.median) <= out.threshold ? out.inliers : out.outliers).push_back(i);
  }
  return out;
}

}  // namespace tachy::geometry
