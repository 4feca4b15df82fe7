// SPDX-License-Identifier: Apache-2.0
// Descriptive statistics of measurement series (distances, residuals, model
// errors): mean, unbiased σ (thesis eqns. 3.45, 5.17), RMS, median,
// percentiles, MAD and a box-plot summary. Every function returns a
// FitResult (fit_result.hpp).
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

/// Scale factor from the MAD to σ for normally distributed data
/// (1/Φ⁻¹(3/4) ≈ 1.4826).
inline constexpr double kMadToSigma = 1.4826;

/// Arithmetic mean. Errors: empty, non-finite.
FitResult<double> mean(std::span<const double> values);

/// Unbiased (N − 1) standard deviation, thesis eqns. 3.45 and 5.17, computed
/// in two passes about the mean so large offsets (site coordinates, long
/// distances) do not cancel. Errors: empty, fewer than 2, non-finite.
FitResult<double> standard_deviation(std::span<const double> values);

/// Root mean square sqrt(Σx²/N) (about zero, not about the mean: the size of
/// residuals). Errors: empty, non-finite.
FitResult<double> rms(std::span<const double> values);

/// Largest |x|. Errors: empty, non-finite.
FitResult<double> max_abs(std::span<const double> values);

/// Percentile p ∈ [0, 100] by linear interpolation between order statistics,
/// NumPy's default ("linear", Hyndman & Fan type 7): with the values sorted
/// ascending as x₀ … x_{N−1} and h = (N − 1)·p/100, the result is
/// x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋+1 − x_⌊h⌋). p = 0 gives the minimum, 100 the maximum.
/// Errors: empty, non-finite, p outside [0, 100].
FitResult<double> percentile(std::span<const double> values, double p);

/// Several percentiles from one sort, in the order of `ps`.
FitResult<std::vector<double>> percentiles(std::span<const double> values,
                                           std::span<const double> ps);

/// Median (= percentile 50: the mean of the two middle values for even N).
FitResult<double> median(std::span<const double> values);

/// Median absolute deviation median(|xᵢ − median(x)|), unscaled; multiply by
/// kMadToSigma for a robust σ. Errors: empty, non-finite.
FitResult<double> median_absolute_deviation(std::span<const double> values);

/// Tukey box plot: quartiles by percentile() above, whiskers at the most
/// extreme data still within 1.5·IQR of the box (so a whisker never extends
/// past the data), everything beyond them an outlier.
struct BoxPlot {
  double median = 0.0;
  double q1 = 0.0;             ///< 25th percentile
  double q3 = 0.0;             ///< 75th percentile
  double iqr = 0.0;            ///< q3 − q1
  double lower_whisker = 0.0;  ///< smallest value ≥ q1 − 1.5·IQR
  double upper_whisker = 0.0;  ///< largest value ≤ q3 + 1.5·IQR
  double minimum = 0.0;
  double maximum = 0.0;
  std::vector<std::size_t> outlier_indices;  ///< into the input, ascending index order
};

/// Errors: empty, non-finite.
FitResult<BoxPlot> box_plot(std::span<const double> values);

}  // namespace tachy::geometry
