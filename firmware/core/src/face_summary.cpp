// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/face_summary.hpp"

#include <cmath>

namespace tachy::core {

void FaceDifferenceLog::Moments::add(double x, std::size_t n) {
  const double delta = x - mean;
  mean += delta / static_cast<double>(n);
  m2 += delta * (x - mean);
}

ErrorEstimate FaceDifferenceLog::Moments::estimate(std::size_t n) const {
  ErrorEstimate e;
  e.mean_rad = mean;
  if (n >= 2) {
    const double sd = std::sqrt(m2 / static_cast<double>(n - 1));
    e.std_dev_rad = sd;
    e.std_error_rad = sd / std::sqrt(static_cast<double>(n));
  }
  return e;
}

void FaceDifferenceLog::add(const FaceDifference& difference, bool flagged) {
  ++count_;
  if (flagged) ++flagged_;
  collimation_.add(difference.collimation_rad, count_);
  index_.add(difference.index_rad, count_);
}

FaceSummary FaceDifferenceLog::summary() const {
  FaceSummary s;
  s.count = count_;
  s.flagged = flagged_;
  s.collimation = collimation_.estimate(count_);
  s.index = index_.estimate(count_);
  return s;
}

}  // namespace tachy::core
