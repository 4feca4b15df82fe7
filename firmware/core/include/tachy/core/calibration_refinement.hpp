// SPDX-License-Identifier: Apache-2.0
// Instrument model extraction, step 4: refinement of the greedy model
// (thesis sec. 4.6) over the 26 parameters of eqn. 4.11 within the bounds of
// eqn. 4.10, by Levenberg–Marquardt (Eigen's unsupported module) with
// derivatives by forward-mode automatic differentiation.
//
// Differences from the thesis' SQP, and why:
//  - Objective: the sum of squared point distances of method B (every point
//    of calibration_model.hpp's SamplePoints, x, y and z), the least-squares
//    form LM needs; the thesis minimises mean + σ of the distances (4.10)
//    with unit weights. Both are small exactly when every distance is; for
//    Gaussian noise least squares is the maximum-likelihood estimate. The
//    report gives eqn. 3.45 of the result either way.
//  - Bounds: translations stay strictly inside (−t_max, t_max), t_max = 1 cm,
//    through t = t_max·tanh(s). Rotations need no bound: they are local
//    angles about the reference rotation (calibration_model.hpp), so ±π is
//    the whole chart, and reported DH angles are wrapped to [−π, π).
//  - Identifiability: the RR chain with two 6-DOF tools has only 20
//    identifiable parameters of the 26 — a screw about joint 1 moves between
//    M_B and (γ₁, d₁), and link 2's (α₂, a₂, γ₂, d₂) is absorbed by the two
//    tool transforms. Left free, these drift without changing the fit
//    (Table 4.5's nonzero link 2 is such drift). So the Jacobian at the
//    start is tested column by column, in a fixed priority order (base,
//    camera, EDM, then α₁, a₁, α₂, a₂, γ₁, d₁, γ₂, d₂): a column whose
//    normalised component outside the span of the ones kept is below
//    rank_tolerance is unidentifiable, reported, and held at its start value.
#pragma once

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "tachy/core/calibration_covariance.hpp"
#include "tachy/core/calibration_model.hpp"
#include "tachy/core/calibration_plan.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/statistics.hpp"

namespace tachy::core {

struct RefinementOptions {
  double translation_bound_m = 1e-2;  ///< t_max = −t_min of eqn. 4.10
  /// Relative size (of a unit column) below which a Jacobian column counts
  /// as lying in the span of the others.
  double rank_tolerance = 1e-7;
  int max_function_evaluations = 4000;
};

struct Identifiability {
  int rank = 0;                ///< of the 26-column Jacobian
  std::vector<int> free;       ///< parameter indices refined
  std::vector<int> redundant;  ///< indices held fixed: unidentifiable given the free ones
  std::vector<std::string> redundant_names() const;
};

/// The Jacobian rank test above, at `parameters`, on these samples.
Identifiability analyse_identifiability(const CalibrationParameters& parameters, const geometry::CameraModel& camera,
                                        std::span<const CalibrationSample> samples,
                                        double rank_tolerance = RefinementOptions{}.rank_tolerance);

struct RefinementResult {
  geometry::DhModel model;
  Identifiability identifiability;
  int iterations = 0;
  int function_evaluations = 0;
  std::string status;       ///< Levenberg–Marquardt's stop reason, snake_case
  bool converged = false;   ///< stopped on a tolerance, not on the evaluation cap
  double initial_rms_m = 0.0;  ///< RMS of the residual coordinates at the start
  double final_rms_m = 0.0;
  std::vector<int> at_bound;   ///< translation parameters within 1 % of t_max
  /// σ₀² (JᵀJ)⁻¹ over identifiability.free at the refined model, in its own
  /// chart (calibration_covariance.hpp); nullopt when there are no more
  /// residual coordinates than free parameters or JᵀJ is singular.
  std::optional<ParameterCovariance> covariance;
};

/// Refines `start` on the estimation samples given. Errors: no samples
/// (kEmptyInput), a start translation outside the bounds or non-positive
/// bound (kInvalidArgument).
geometry::FitResult<RefinementResult> refine_model(const geometry::DhModel& start, const geometry::CameraModel& camera,
                                                   std::span<const CalibrationSample> samples,
                                                   const RefinementOptions& options = {});

}  // namespace tachy::core
