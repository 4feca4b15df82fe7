// SPDX-License-Identifier: Apache-2.0
// FitResult<T>: the value-or-error type every fitting and estimation function
// of the geometry library returns (statistics, plane, line and circle fits,
// line geometry, registration, RANSAC). A function never returns NaN
// silently: empty, too short or non-finite input is an error with a stable
// code and a message saying what was wrong.
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>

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

}  // namespace tachy::geometry
