// SPDX-License-Identifier: Apache-2.0
// The integrity verdict of a result a user may act on (a corner, a station
// pose, a measurement): the checks that were made, each with its value, its
// limit and how the limit was derived, and whether all of them held. A result
// whose verdict is not good is never installed or reported as good; the job
// fails with a specific code and the verdict in its error data, so that the
// user sees which check failed, by how much, and what to do instead.
//
// Limits come from statistics, not from tuning to a study: the variance
// factor test (σ₀ against the instrument's a-priori σ) uses the χ²
// distribution of the weighted residual sum at a stated false-alarm rate;
// geometric limits state the tolerance they express in `basis`.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace tachy::core {

/// Which side of its limit a check's value must lie on.
enum class CheckBound { at_most, at_least };

struct IntegrityCheck {
  std::string name;   ///< stable snake_case, e.g. "sigma0_ratio"; clients match on it
  double value = 0.0;
  double limit = 0.0;
  CheckBound bound = CheckBound::at_most;
  std::string unit;   ///< "m", "rad", "" for ratios and counts
  std::string basis;  ///< one line: where the limit comes from

  /// value within limit; a NaN value never passes.
  bool passed() const;
};

/// The checks made on one result, in the order they were made.
class Integrity {
 public:
  /// Adds a check and returns whether it passed.
  bool check(std::string name, double value, CheckBound bound, double limit, std::string unit,
             std::string basis);
  void add(IntegrityCheck c) { checks_.push_back(std::move(c)); }
  /// Appends another result's checks, their names prefixed ("corner." …).
  void merge(const Integrity& other, std::string_view prefix);

  bool good() const;
  const std::vector<IntegrityCheck>& checks() const { return checks_; }
  /// The checks that failed, in order.
  std::vector<const IntegrityCheck*> failures() const;
  const IntegrityCheck* find(std::string_view name) const;

 private:
  std::vector<IntegrityCheck> checks_;
};

/// {"verdict": "good" | "failed", "checks": [{name, value, limit, bound:
/// "at_most" | "at_least", unit, basis, passed}], "failed": [names]}.
nlohmann::json integrity_json(const Integrity& integrity);

/// x as JSON, or null when it is not finite (JSON has no NaN or infinity).
nlohmann::json finite_or_null(double x);

/// One line naming each failed check with its value and limit, e.g.
/// "sigma0_ratio 8.1 > 1.9; rejected_fraction 0.37 > 0.2" (4 significant digits).
std::string failure_summary(const Integrity& integrity);

/// The false-alarm rate of every statistical integrity test unless a caller
/// states another: a good result is refused in 1 of 1000 tests.
inline constexpr double kIntegrityFalseAlarmRate = 1e-3;

/// The upper (1 − alpha) quantile of the χ² distribution with `dof` degrees
/// of freedom (dof > 0, 0 < alpha < 1).
double chi_square_upper_quantile(double alpha, double dof);

/// The variance factor test (global test of an adjustment): with redundancy
/// r = n − u and a-priori σ, r·σ₀²/σ² ~ χ²(r) when the model holds, so the
/// ratio σ₀/σ is refused above sqrt(χ²_{1−α}(r) / r). Returns that limit.
double sigma0_ratio_limit(double alpha, double redundancy);

}  // namespace tachy::core
