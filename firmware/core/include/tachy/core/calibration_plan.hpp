// SPDX-License-Identifier: Apache-2.0
// Instrument model extraction, step 1: what to record (thesis sec. 3.1.2,
// fig. 3.6). The instrument's own point transfer functions (Table 3.2) are
// sampled while one joint turns at a time:
//  - joint 1: φ over [0, 2π) in equal steps at θ = π/2;
//  - joint 2: θ over (0, π) at φ = 0, without the critical regions of sec. 4.7
//    (near the pole θ = 0 and θ ≥ ¾π, the non-measurable region);
//  - optionally a cross-validation grid over the full parameter space
//    (fig. 3.6c) with the same critical regions left out.
// At every direction five points are recorded (all in the instrument base
// frame): IP_DIST at d = 1 m and 2 m (eqns. 3.5, 3.41) and IP_IMG at the
// principal point and one pixel off in u and in v, at ray length 1 m
// (eqns. 3.6, 3.33, 3.34).
//
// Who answers IP_DIST / IP_IMG is the driver's business (the job on the
// controller, tachy-lab's loop): on the simulator the instrument's own model
// at its true axis position; see PROTOCOL.md "calibrate.dh".
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

namespace tachy::core {

/// The artificial EDM distances of eqn. 3.41 (S_d = (1 m, 2 m)).
inline constexpr double kCalibrationNearDistanceM = 1.0;
inline constexpr double kCalibrationFarDistanceM = 2.0;
/// d_CAM of eqn. 3.34.
inline constexpr double kCalibrationCameraRayLengthM = 1.0;
/// Sec. 4.7's critical regions, as this implementation sets them: θ within
/// 10° of the zenith, and θ ≥ ¾π (the thesis' bound; the nadir side an
/// instrument cannot see).
inline constexpr double kCalibrationPoleMarginRad = geometry::rad_from_deg(10.0);
inline constexpr double kCalibrationCriticalVRad = 0.75 * geometry::kPi;
/// θ range of the joint-2 sweep and of the cross-validation grid: [10°, 130°],
/// 5° clear of the critical region at ¾π.
inline constexpr double kCalibrationMinVRad = kCalibrationPoleMarginRad;
inline constexpr double kCalibrationMaxVRad = kCalibrationCriticalVRad - geometry::rad_from_deg(5.0);

/// Bounds on the plan, so a job's size and duration are bounded.
inline constexpr std::size_t kMinCalibrationSamplesPerJoint = 4;  ///< consecutive joint-1 samples < π apart (3.14)
inline constexpr std::size_t kMaxCalibrationSamplesPerJoint = 360;
inline constexpr std::size_t kMaxCalibrationGridSteps = 72;

enum class CalibrationSet {
  kJoint1,           ///< φ sweep at θ = π/2 (estimation set)
  kJoint2,           ///< θ sweep at φ = 0 (estimation set)
  kCrossValidation,  ///< full parameter space grid (evaluation only)
};

/// Stable name: "joint1", "joint2", "cross_validation".
std::string to_string(CalibrationSet set);

struct CalibrationPlanOptions {
  std::size_t samples_per_joint = 15;
  /// Cross-validation grid: hz_steps × v_steps directions, φ = 2πi/hz_steps,
  /// θ evenly over [kCalibrationMinVRad, kCalibrationMaxVRad]. 0 × 0: none.
  std::size_t cross_validation_hz_steps = 12;
  std::size_t cross_validation_v_steps = 5;
};

/// One direction to visit and the set it belongs to.
struct CalibrationRequest {
  geometry::JointAngles command;  ///< (φ, θ) to move to
  CalibrationSet set = CalibrationSet::kJoint1;
};

/// Empty when the options are valid; else which field is wrong and why.
struct CalibrationPlanError {
  std::string field;
  std::string message;
};

/// Checks the options (samples_per_joint in [4, 360], grid steps ≤ 72 each
/// and both zero or both ≥ 2 for v, ≥ 1 for hz).
std::optional<CalibrationPlanError> check_plan_options(const CalibrationPlanOptions& options);

/// The requests in measurement order: joint 1 sweep (increasing φ), joint 2
/// sweep (increasing θ), then the grid row by row. Precondition: the options
/// pass check_plan_options (std::invalid_argument otherwise).
std::vector<CalibrationRequest> calibration_plan(const CalibrationPlanOptions& options);

/// The three pixels of eqn. 3.33: the principal point, +1 px in u, +1 px in v.
std::array<Eigen::Vector2d, 3> calibration_pixels(const geometry::CameraModel& camera);

/// What was recorded at one direction. Points in the instrument base frame, metres.
struct CalibrationSample {
  CalibrationSet set = CalibrationSet::kJoint1;
  /// The control values the model is evaluated at: the encoder reading after
  /// the move (the commanded direction plus the servo's pointing error plus
  /// the encoder's noise), as the controller knows them.
  geometry::JointAngles q;
  Eigen::Vector3d edm_near = Eigen::Vector3d::Zero();       ///< IP_DIST(q, 1 m)
  Eigen::Vector3d edm_far = Eigen::Vector3d::Zero();        ///< IP_DIST(q, 2 m)
  Eigen::Vector3d cam_principal = Eigen::Vector3d::Zero();  ///< IP_IMG(q, c, 1 m)
  Eigen::Vector3d cam_u = Eigen::Vector3d::Zero();          ///< IP_IMG(q, c + (1, 0), 1 m)
  Eigen::Vector3d cam_v = Eigen::Vector3d::Zero();          ///< IP_IMG(q, c + (0, 1), 1 m)
};

/// The instrument's own point transfer functions at the pose of one sample.
using DistanceTransfer = std::function<Eigen::Vector3d(double distance_m)>;
using PixelTransfer = std::function<Eigen::Vector3d(const Eigen::Vector2d& pixel_px, double ray_length_m)>;

/// Records the five points of one request through the given transfer functions.
CalibrationSample record_calibration_sample(const CalibrationRequest& request, const geometry::JointAngles& q,
                                            const geometry::CameraModel& camera, const DistanceTransfer& ip_dist,
                                            const PixelTransfer& ip_img);

/// The same through a known model (tests, and the simulator's ground truth):
/// IP_DIST and IP_IMG of Table 3.2 on `model` at `q_true`, recorded with
/// control values `q_recorded`.
CalibrationSample sample_from_model(const geometry::DhModel& model, const geometry::CameraModel& camera,
                                    const CalibrationRequest& request, const geometry::JointAngles& q_true,
                                    const geometry::JointAngles& q_recorded);

}  // namespace tachy::core
