// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_error.hpp"

#include <algorithm>
#include <cmath>

#include "tachy/core/calibration_model.hpp"

namespace tachy::core {

ErrorStatistics error_statistics(std::span<const double> d) {
  ErrorStatistics out;
  out.count = d.size();
  if (d.empty()) return out;
  double sum = 0.0;
  for (double x : d) sum += x;
  out.mean_m = sum / static_cast<double>(d.size());
  if (d.size() > 1) {
    double squares = 0.0;
    for (double x : d) squares += (x - out.mean_m) * (x - out.mean_m);
    out.sigma_m = std::sqrt(squares / static_cast<double>(d.size() - 1));
  }
  return out;
}

namespace {

struct Distances {
  std::vector<double> edm, camera;
  ToolErrors statistics() const {
    std::vector<double> pooled = edm;
    pooled.insert(pooled.end(), camera.begin(), camera.end());
    return {error_statistics(edm), error_statistics(camera), error_statistics(pooled)};
  }
};

std::vector<CalibrationSample> select(std::span<const CalibrationSample> samples, bool cross_validation) {
  std::vector<CalibrationSample> out;
  for (const auto& s : samples) {
    if ((s.set == CalibrationSet::kCrossValidation) == cross_validation) out.push_back(s);
  }
  return out;
}

}  // namespace

ModelError model_error(const geometry::DhModel& model, const geometry::CameraModel& camera,
                       std::span<const CalibrationSample> samples) {
  Distances a, b;
  for (const auto& s : samples) {
    const SamplePoints measured = measured_points(s);
    const SamplePoints predicted = predicted_points(model, camera, s.q);
    auto distance = [&](int i) {
      return (measured[static_cast<std::size_t>(i)] - predicted[static_cast<std::size_t>(i)]).norm();
    };
    for (int i : {kEdmNear, kEdmFar}) a.edm.push_back(distance(i));
    a.camera.push_back(distance(kCamPrincipal));
    for (int i : {kEdmNear, kEdmFar, kEdmX}) b.edm.push_back(distance(i));
    for (int i : {kCamPrincipal, kCamX, kCamY}) b.camera.push_back(distance(i));
  }
  return {a.statistics(), b.statistics()};
}

std::vector<CalibrationSample> estimation_samples(std::span<const CalibrationSample> samples) {
  return select(samples, false);
}

std::vector<CalibrationSample> cross_validation_samples(std::span<const CalibrationSample> samples) {
  return select(samples, true);
}

double ToolPoseDiscrepancy::max_translation_m() const {
  return std::max(edm.max_translation_m, camera.max_translation_m);
}

double ToolPoseDiscrepancy::max_rotation_rad() const { return std::max(edm.max_rotation_rad, camera.max_rotation_rad); }

namespace {

void accumulate(PoseDiscrepancy& d, const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  d.max_translation_m = std::max(d.max_translation_m, (A.translation() - B.translation()).norm());
  // The angle from the rotation vector: accurate for small angles, where
  // acos of the trace would lose half the digits.
  const Eigen::AngleAxisd rel(A.linear().transpose() * B.linear());
  d.max_rotation_rad = std::max(d.max_rotation_rad, std::abs(rel.angle()));
}

}  // namespace

ToolPoseDiscrepancy compare_tool_poses(const geometry::DhModel& a, const geometry::DhModel& b,
                                       std::span<const geometry::JointAngles> joints) {
  ToolPoseDiscrepancy out;
  for (const auto& q : joints) {
    const auto pa = geometry::forward_kinematics(a, q);
    const auto pb = geometry::forward_kinematics(b, q);
    accumulate(out.edm, pa.T_base_edm, pb.T_base_edm);
    accumulate(out.camera, pa.T_base_cam, pb.T_base_cam);
  }
  return out;
}

}  // namespace tachy::core
