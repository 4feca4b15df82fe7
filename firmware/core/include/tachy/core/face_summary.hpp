// SPDX-License-Identifier: Apache-2.0
// The face I/II differences of a session, summarised as a surveyor's quick
// check of the collimation and index errors: every two-face measurement adds
// its c and i; the summary gives their count, mean, experimental standard
// deviation (n − 1) and the standard error of the mean. Pure: no I/O.
#pragma once

#include <cstddef>
#include <optional>

#include "tachy/core/two_face.hpp"

namespace tachy::core {

/// Mean, experimental standard deviation and standard error of one error
/// estimate over the session [rad]; the deviations need n ≥ 2.
struct ErrorEstimate {
  double mean_rad = 0.0;
  std::optional<double> std_dev_rad;
  std::optional<double> std_error_rad;
};

struct FaceSummary {
  std::size_t count = 0;
  std::size_t flagged = 0;  ///< measurements whose difference exceeded the tolerance
  ErrorEstimate collimation;
  ErrorEstimate index;
};

class FaceDifferenceLog {
 public:
  void add(const FaceDifference& difference, bool flagged);
  void clear() { *this = FaceDifferenceLog{}; }
  FaceSummary summary() const;

 private:
  /// Welford's running moments: exact to rounding for any session length.
  struct Moments {
    double mean = 0.0;
    double m2 = 0.0;
    void add(double x, std::size_t n);
    ErrorEstimate estimate(std::size_t n) const;
  };
  std::size_t count_ = 0;
  std::size_t flagged_ = 0;
  Moments collimation_;
  Moments index_;
};

}  // namespace tachy::core
