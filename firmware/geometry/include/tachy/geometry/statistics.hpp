// SPDX-License-Identifier: Apache-2.0
// Descriptive statistics of measurement series (distances, residuals, model
// errors): mean, unbiased σ (thesis eqns. 3.45, 5.17), RMS, median,
// percentiles, MAD and a box-plot summary.
//
// Also home of FitResult<T>, the value-or-error type every fitting and
// estimation function of this group returns (statistics is the bottom of their
// dependency order: plane, line and circle fits, registration and RANSAC all
// build on it). A function never returns NaN silently: empty, too short or
// non-finite input is an error with a stable code and a message saying what
// was wrong.
#pragma once

#include <cstddef>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace tachy::geometry {

/// Why an estimate could not be made. Stable: to_string() gives the code
/// clients and logs see.
enum class FitErrc {
  kEmptyInput,         ///< no values or points at all
  kTooFewPoints,       ///< fewer than the estimator's minimum (σ needs 2, a plane 3, …)
  kNonFiniteInput,     ///< a NaN or infinity among the inputs
  kCoincidentPoints,   ///< all points (numerically) at one position
  kCollinearPoints,    ///< points on one line where a plane/circle/rotation needs more
  kSizeMismatch,       ///< paired inputs of different lengths
  kInvalidArgument,    ///< a parameter out of its documented range
  kAmbiguousOrientation,  ///< the point order does not define a rotation sense
  kNoConsensus,        ///< RANSAC found no model supported by enough points
};

/// Stable snake_case identifier ("too_few_points", …).
std::string_view to_string(FitErrc code);

struct FitError {
  FitErrc code;
  std::string message;  ///< human-readable, names the offending quantity
};

/// Either a T or a FitError. Accessing the value of an error result throws
/// std::logic_error carrying the error's code and message, so a forgotten
/// check fails loudly instead of reading garbage.
template <class T>
class [[nodiscard]] FitResult {
 public:
  // Implicit on purpose: `return value;` and `return FitError{…};` both work.
  FitResult(T value) : state_(std::in_place_index<0>, std::move(value)) {}
  FitResult(FitError error) : state_(std::in_place_index<1>, std::move(error)) {}

  bool has_value() const noexcept { return state_.index() == 0; }
  explicit operator bool() const noexcept { return has_value(); }

  const T& value() const& {
    check();
    return std::get<0>(state_);
  }
  T& value() & {
    check();
    return std::get<0>(state_);
  }
  T&& value() && {
    check();
    return std::get<0>(std::move(state_));
  }
  const T& operator*() const& { return value(); }
  T& operator*() & { return value(); }
  const T* operator->() const { return &value(); }
  T* operator->() { return &value(); }

  /// Precondition: !has_value() (throws std::logic_error otherwise).
  const FitError& error() const {
    if (has_value()) throw std::logic_error("FitResult::error() called on a result holding a value");
    return std::get<1>(state_);
  }

 private:
  void check() const {
    if (!has_value()) {
      const FitError& e = std::get<1>(state_);
      throw std::logic_error(std::string(to_string(e.code)) + ": " + e.message);
    }
  }
  std::variant<T, FitError> state_;
};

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
