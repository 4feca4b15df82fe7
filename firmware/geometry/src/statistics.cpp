// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/statistics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>

namespace tachy::geometry {

namespace {

// Empty or non-finite input is the one failure every function here shares.
std::optional<FitError> check_values(std::span<const double> values, const char* what) {
  if (values.empty()) return FitError{FitErrc::kEmptyInput, fmt::format("{}: no values", what)};
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i])) {
      return FitError{FitErrc::kNonFiniteInput,
                      fmt::format("{}: value {} is not finite ({})", what, i, values[i])};
    }
  }
  return std::nullopt;
}

std::vector<double> sorted_copy(std::span<const double> values) {
  std::vector<double> sorted(values.begin(), values.end());
  std::sort(sorted.begin(), sorted.end());
  return sorted;
}

// NumPy "linear" on an ascending, non-empty, finite sequence; p already checked.
double percentile_of_sorted(const std::vector<double>& sorted, double p) {
  const double h = static_cast<double>(sorted.size() - 1) * p / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(h));
  if (lo + 1 >= sorted.size()) return sorted.back();
  const double frac = h - static_cast<double>(lo);
  // Clamped so rounding can never leave the bracketing pair (keeps p ↦ value
  // monotonic and every quartile within [min, max]).
  return std::clamp(sorted[lo] + frac * (sorted[lo + 1] - sorted[lo]), sorted[lo], sorted[lo + 1]);
}

std::optional<FitError> check_percent(double p) {
  if (!(p >= 0.0 && p <= 100.0)) {
    return FitError{FitErrc::kInvalidArgument,
                    fmt::format("percentile: p = {} is outside [0, 100]", p)};
  }
  return std::nullopt;
}

double mean_unchecked(std::span<const double> values) {
  double sum = 0.0;
  for (double v : values) sum += v;
  return sum / static_cast<double>(values.size());
}

double median_unchecked(std::span<const double> values) {
  return percentile_of_sorted(sorted_copy(values), 50.0);
}

}  // namespace

FitResult<double> mean(std::span<const double> values) {
  if (auto e = check_values(values, "mean")) return *e;
  return mean_unchecked(values);
}

FitResult<double> standard_deviation(std::span<const double> values) {
  if (auto e = check_values(values, "standard_deviation")) return *e;
  if (values.size() < 2) {
    return FitError{FitErrc::kTooFewPoints,
                    "standard_deviation: the unbiased estimate needs at least 2 values, got 1"};
  }
  const double m = mean_unchecked(values);
  // Corrected two-pass sum: the second term removes the rounding error of m.
  double sum_sq = 0.0;
  double sum = 0.0;
  for (double v : values) {
    const double d = v - m;
    sum_sq += d * d;
    sum += d;
  }
  const double n = static_cast<double>(values.size());
  const double ss = std::max(0.0, sum_sq - sum * sum / n);
  return std::sqrt(ss / (n - 1.0));
}

FitResult<double> rms(std::span<const double> values) {
  if (auto e = check_values(values, "rms")) return *e;
  double sum_sq = 0.0;
  for (double v : values) sum_sq += v * v;
  return std::sqrt(sum_sq / static_cast<double>(values.size()));
}

FitResult<double> max_abs(std::span<const double> values) {
  if (auto e = check_values(values, "max_abs")) return *e;
  double m = 0.0;
  for (double v : values) m = std::max(m, std::abs(v));
  return m;
}

FitResult<double> percentile(std::span<const double> values, double p) {
  if (auto e = check_values(values, "percentile")) return *e;
  if (auto e = check_percent(p)) return *e;
  return percentile_of_sorted(sorted_copy(values), p);
}

FitResult<std::vector<double>> percentiles(std::span<const double> values,
                                           std::span<const double> ps) {
  if (auto e = check_values(values, "percentiles")) return *e;
  for (double p : ps) {
    if (auto e = check_percent(p)) return *e;
  }
  const std::vector<double> sorted = sorted_copy(values);
  std::vector<double> out;
  out.reserve(ps.size());
  for (double p : ps) out.push_back(percentile_of_sorted(sorted, p));
  return out;
}

FitResult<double> median(std::span<const double> values) {
  if (auto e = check_values(values, "median")) return *e;
  return median_unchecked(values);
}

FitResult<double> median_absolute_deviation(std::span<const double> values) {
  if (auto e = check_values(values, "median_absolute_deviation")) return *e;
  const double med = median_unchecked(values);
  std::vector<double> deviations;
  deviations.reserve(values.size());
  for (double v : values) deviations.push_back(std::abs(v - med));
  return median_unchecked(deviations);
}

FitResult<BoxPlot> box_plot(std::span<const double> values) {
  if (auto e = check_values(values, "box_plot")) return *e;
  const std::vector<double> sorted = sorted_copy(values);
  BoxPlot box;
  box.median = percentile_of_sorted(sorted, 50.0);
  box.q1 = percentile_of_sorted(sorted, 25.0);
  box.q3 = percentile_of_sorted(sorted, 75.0);
  box.iqr = box.q3 - box.q1;
  box.minimum = sorted.front();
  box.maximum = sorted.back();
  const double lower_fence = box.q1 - 1.5 * box.iqr;
  const double upper_fence = box.q3 + 1.5 * box.iqr;
  // q1 and q3 lie within [min, max], so some datum lies inside each fence and
  // the whiskers are always real data points.
  box.lower_whisker = *std::lower_bound(sorted.begin(), sorted.end(), lower_fence);
  box.upper_whisker = *(std::upper_bound(sorted.begin(), sorted.end(), upper_fence) - 1);
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] < lower_fence || values[i] > upper_fence) box.outlier_indices.push_back(i);
  }
  return box;
}

}  // namespace tachy::geometry
