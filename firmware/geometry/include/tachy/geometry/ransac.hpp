// SPDX-License-Identifier: Apache-2.0
// Robust estimation: RANSAC for planes and lines (the outlier-robust support
// plane the thesis lists in §5.1.4.2 and as future work in §5.3) and MAD-based
// outlier rejection of a measurement series (§5.2.2.1, with eqns. 5.16–5.18).
//
// Deterministic: the only randomness is a std::mt19937_64 seeded from the
// options, so one seed gives one answer on one platform.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "tachy/geometry/fit_result.hpp"
#include "tachy/geometry/line_fit.hpp"
#include "tachy/geometry/plane_fit.hpp"

namespace tachy::geometry {

struct RansacOptions {
  /// A point is an inlier when its distance to the model is at most this,
  /// metres; typically 2–3 σ of the range noise. Must be > 0.
  double inlier_threshold_m = 0.005;
  /// Probability of drawing at least one all-inlier sample, in (0, 1): the
  /// iteration count adapts to log(1 − confidence)/log(1 − wˢ) with w the
  /// best inlier ratio so far and s the sample size (3 plane, 2 line).
  double confidence = 0.999;
  /// Hard cap on samples drawn (including degenerate ones), ≥ 1.
  std::size_t max_iterations = 10000;
  std::uint64_t seed = 0;
  /// Least-squares refit on the inliers, re-classify, repeat while the
  /// inlier set changes, at most this many times.
  std::size_t max_refinements = 5;
};

struct RansacPlane {
  PlaneFit fit;                      ///< least-squares fit on the final inliers
  std::vector<std::size_t> inliers;  ///< ascending indices into the input
  std::vector<double> residuals_m;   ///< signed distance of every input point to fit.plane
  std::size_t iterations = 0;        ///< samples drawn
};

struct RansacLine {
  LineFit fit;
  std::vector<std::size_t> inliers;
  std::vector<double> residuals_m;  ///< distance of every input point to fit.line (≥ 0)
  std::size_t iterations = 0;
};

/// Errors: empty, fewer than 3 points, non-finite, kInvalidArgument for
/// options out of range, kNoConsensus when no sample is supported by at least
/// 3 points (e.g. all points collinear) or the inliers are degenerate.
FitResult<RansacPlane> ransac_plane(std::span<const Eigen::Vector3d> points, const RansacOptions& options);

/// Errors as ransac_plane with 2 as the minimum.
FitResult<RansacLine> ransac_line(std::span<const Eigen::Vector3d> points, const RansacOptions& options);

struct MadRejection {
  double median = 0.0;
  double mad = 0.0;              ///< unscaled median absolute deviation
  double sigma = 0.0;            ///< kMadToSigma·mad, the robust σ
  double threshold = 0.0;        ///< k·sigma: |x − median| above it is an outlier
  std::vector<std::size_t> inliers;   ///< ascending indices
  std::vector<std::size_t> outliers;  ///< ascending indices
};

/// Keeps values with |x − median| ≤ k·1.4826·MAD (thesis §5.2.2.1 uses
/// k = 3 on the corner-to-corner distances, then recomputes eqn. 5.17 on the
/// rest). If more than half the values are equal the MAD is 0 and only those
/// values survive: that is the rule, not a failure.
/// Errors: empty, non-finite, kInvalidArgument for k ≤ 0 or non-finite.
FitResult<MadRejection> reject_outliers_mad(std::span<const double> values, double k = 3.0);

}  // namespace tachy::geometry
