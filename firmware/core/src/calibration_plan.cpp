// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_plan.hpp"

#include <fmt/format.h>

#include <stdexcept>

#include "tachy/geometry/point_transfer.hpp"

namespace tachy::core {

using geometry::JointAngles;
using geometry::kPi;
using geometry::kTwoPi;

std::string to_string(CalibrationSet set) {
  switch (set) {
    case CalibrationSet::kJoint1: return "joint1";
    case CalibrationSet::kJoint2: return "joint2";
    case CalibrationSet::kCrossValidation: return "cross_validation";
  }
  return "joint1";
}

std::optional<CalibrationPlanError> check_plan_options(const CalibrationPlanOptions& o) {
  if (o.samples_per_joint < kMinCalibrationSamplesPerJoint || o.samples_per_joint > kMaxCalibrationSamplesPerJoint) {
    return CalibrationPlanError{"samples_per_joint",
                                fmt::format("must be in [{}, {}], got {}", kMinCalibrationSamplesPerJoint,
                                            kMaxCalibrationSamplesPerJoint, o.samples_per_joint)};
  }
  const bool no_grid = o.cross_validation_hz_steps == 0 && o.cross_validation_v_steps == 0;
  if (!no_grid) {
    if (o.cross_validation_hz_steps < 1 || o.cross_validation_hz_steps > kMaxCalibrationGridSteps) {
      return CalibrationPlanError{"cross_validation_hz_steps",
                                  fmt::format("must be in [1, {}] (or both grid sizes 0), got {}",
                                              kMaxCalibrationGridSteps, o.cross_validation_hz_steps)};
    }
    if (o.cross_validation_v_steps < 2 || o.cross_validation_v_steps > kMaxCalibrationGridSteps) {
      return CalibrationPlanError{"cross_validation_v_steps",
                                  fmt::format("must be in [2, {}] (or both grid sizes 0), got {}",
                                              kMaxCalibrationGridSteps, o.cross_validation_v_steps)};
    }
  }
  return std::nullopt;
}

namespace {

double v_step(std::size_t i, std::size_t count) {
  return kCalibrationMinVRad +
         (kCalibrationMaxVRad - kCalibrationMinVRad) * static_cast<double>(i) / static_cast<double>(count - 1);
}

}  // namespace

std::vector<CalibrationRequest> calibration_plan(const CalibrationPlanOptions& options) {
  if (auto error = check_plan_options(options)) {
    throw std::invalid_argument("calibration_plan: " + error->field + " " + error->message);
  }
  std::vector<CalibrationRequest> plan;
  const std::size_t n = options.samples_per_joint;
  plan.reserve(2 * n + options.cross_validation_hz_steps * options.cross_validation_v_steps);
  // Joint 1: N equal steps over [0, 2π), so consecutive samples are 2π/N < π
  // apart as the sign correction of eqn. 3.14 needs (footnote 5).
  for (std::size_t i = 0; i < n; ++i) {
    plan.push_back({JointAngles{kTwoPi * static_cast<double>(i) / static_cast<double>(n), kPi / 2},
                    CalibrationSet::kJoint1});
  }
  for (std::size_t i = 0; i < n; ++i) plan.push_back({JointAngles{0.0, v_step(i, n)}, CalibrationSet::kJoint2});
  for (std::size_t r = 0; r < options.cross_validation_v_steps; ++r) {
    for (std::size_t c = 0; c < options.cross_validation_hz_steps; ++c) {
      // Serpentine rows keep the telescope from flying back across the circle.
      const std::size_t k = r % 2 == 0 ? c : options.cross_validation_hz_steps - 1 - c;
      const double phi = kTwoPi * static_cast<double>(k) / static_cast<double>(options.cross_validation_hz_steps);
      plan.push_back({JointAngles{phi, v_step(r, options.cross_validation_v_steps)},
                      CalibrationSet::kCrossValidation});
    }
  }
  return plan;
}

std::array<Eigen::Vector2d, 3> calibration_pixels(const geometry::CameraModel& camera) {
  const Eigen::Vector2d c = camera.principal_point_px();
  return {c, c + Eigen::Vector2d(1.0, 0.0), c + Eigen::Vector2d(0.0, 1.0)};
}

CalibrationSample record_calibration_sample(const CalibrationRequest& request, const JointAngles& q,
                                            const geometry::CameraModel& camera, const DistanceTransfer& ip_dist,
                                            const PixelTransfer& ip_img) {
  const auto pixels = calibration_pixels(camera);
  CalibrationSample s;
  s.set = request.set;
  s.q = q;
  s.edm_near = ip_dist(kCalibrationNearDistanceM);
  s.edm_far = ip_dist(kCalibrationFarDistanceM);
  s.cam_principal = ip_img(pixels[0], kCalibrationCameraRayLengthM);
  s.cam_u = ip_img(pixels[1], kCalibrationCameraRayLengthM);
  s.cam_v = ip_img(pixels[2], kCalibrationCameraRayLengthM);
  return s;
}

CalibrationSample sample_from_model(const geometry::DhModel& model, const geometry::CameraModel& camera,
                                    const CalibrationRequest& request, const JointAngles& q_true,
                                    const JointAngles& q_recorded) {
  return record_calibration_sample(
      request, q_recorded, camera,
      [&](double d) { return geometry::point_from_distance(model, q_true, d); },
      [&](const Eigen::Vector2d& px, double mu) { return geometry::point_from_pixel(model, camera, q_true, px, mu); });
}

}  // namespace tachy::core
