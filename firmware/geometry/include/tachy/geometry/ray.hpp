// SPDX-License-Identifier: Apache-2.0
// A ray for mesh queries: the EDM beam's centre line, a camera pixel's line of
// sight, a visibility check between two points. Double precision throughout
// (the thesis' simulator cast rays in 32-bit floats, chapter 4.9; tachy does not).
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace tachy::geometry {

/// The half-open segment origin + t·direction, t ∈ [t_min_m, t_max_m], in the
/// frame of whatever mesh it is cast against.
///
/// Invariants (make_ray establishes them; queries assume them): origin finite,
/// direction a finite unit vector (so t is a distance in metres), and
/// 0 ≤ t_min_m ≤ t_max_m (t_max_m may be +∞).
struct Ray {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();     ///< p_frame, metres
  Eigen::Vector3d direction = Eigen::Vector3d::UnitZ();  ///< unit vector, frame axes
  double t_min_m = 0.0;
  double t_max_m = std::numeric_limits<double>::infinity();

  /// The point at distance t_m along the ray, in the ray's frame.
  Eigen::Vector3d at(double t_m) const { return origin + t_m * direction; }
};

/// Builds a ray, normalising direction. Throws std::invalid_argument when the
/// origin is not finite, the direction is zero or not finite, or the range is
/// not 0 ≤ t_min_m ≤ t_max_m.
inline Ray make_ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                    double t_min_m = 0.0,
                    double t_max_m = std::numeric_limits<double>::infinity()) {
  if (!origin.allFinite()) throw std::invalid_argument("make_ray: origin is not finite");
  const double length = direction.norm();
  if (!std::isfinite(length) || !(length > 0.0)) {
    throw std::invalid_argument("make_ray: direction must be finite and non-zero");
  }
  // NaN fails both comparisons, so a NaN bound is rejected here as well.
  if (!(t_min_m >= 0.0 && t_min_m <= t_max_m)) {
    throw std::invalid_argument("make_ray: range must satisfy 0 <= t_min_m <= t_max_m");
  }
  return Ray{origin, direction / length, t_min_m, t_max_m};
}

/// The ray from `from` towards `to`, ending exactly at `to` (t_max_m = |to − from|):
/// a line-of-sight test between two points. Throws std::invalid_argument when
/// the points coincide or are not finite.
inline Ray make_segment_ray(const Eigen::Vector3d& from, const Eigen::Vector3d& to) {
  if (!from.allFinite() || !to.allFinite()) {
    throw std::invalid_argument("make_segment_ray: end points must be finite");
  }
  const Eigen::Vector3d delta = to - from;
  const double length_m = delta.norm();
  if (!(length_m > 0.0)) throw std::invalid_argument("make_segment_ray: end points coincide");
  return Ray{from, delta / length_m, 0.0, length_m};
}

}  // namespace tachy::geometry
