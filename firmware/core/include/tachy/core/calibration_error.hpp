// SPDX-License-Identifier: Apache-2.0
// Instrument model extraction, step 3: the model error of thesis sec. 3.2 —
// mean point distance and unbiased σ (eqn. 3.45) between the points the
// instrument's API gave and the points a model predicts, per end-effector and
// pooled ("compound"), by method A (positions along the EDM ray and the
// principal ray) and method B (rotations about both rays too), Table 3.1.
// The point sets are those of calibration_model.hpp (SamplePoint).
//
// Also the ground-truth comparison for simulated instruments: how far two
// models' tool poses lie apart over a set of joint values.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "tachy/core/calibration_plan.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

namespace tachy::core {

/// Eqn. 3.45 over `count` point distances (σ = 0 for a single distance).
struct ErrorStatistics {
  double mean_m = 0.0;
  double sigma_m = 0.0;
  std::size_t count = 0;
};

struct ToolErrors {
  ErrorStatistics edm;
  ErrorStatistics camera;
  ErrorStatistics compound;  ///< the EDM and camera distances pooled
};

struct ModelError {
  ToolErrors method_a;
  ToolErrors method_b;
};

/// Eqn. 3.45 of the given distances; an empty span gives count 0.
ErrorStatistics error_statistics(std::span<const double> distances_m);

/// The model error of `model` on `samples` (every sample given is used).
ModelError model_error(const geometry::DhModel& model, const geometry::CameraModel& camera,
                       std::span<const CalibrationSample> samples);

/// The samples of the estimation sets (joint 1 and 2) or of the cross-validation grid.
std::vector<CalibrationSample> estimation_samples(std::span<const CalibrationSample> samples);
std::vector<CalibrationSample> cross_validation_samples(std::span<const CalibrationSample> samples);

struct PoseDiscrepancy {
  double max_translation_m = 0.0;  ///< largest distance between the tool origins
  double max_rotation_rad = 0.0;   ///< largest angle of R_aᵀ·R_b
};

struct ToolPoseDiscrepancy {
  PoseDiscrepancy edm;
  PoseDiscrepancy camera;
  double max_translation_m() const;
  double max_rotation_rad() const;
};

/// Largest differences of the EDM and camera tool poses M_{B,T} (eqn. 3.4)
/// of two models over the given joint values.
ToolPoseDiscrepancy compare_tool_poses(const geometry::DhModel& a, const geometry::DhModel& b,
                                       std::span<const geometry::JointAngles> joints);

}  // namespace tachy::core
