// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_procedure.hpp"

#include <stdexcept>

#include "tachy/core/calibration_integrity.hpp"
#include "tachy/geometry/rotations.hpp"

namespace tachy::core {

using geometry::FitErrc;
using geometry::FitError;
using geometry::FitResult;
using nlohmann::json;

FitResult<CalibrationOutcome> run_calibration(std::span<const CalibrationSample> samples,
                                              const geometry::CameraModel& camera, const RefinementOptions& options) {
  const std::vector<CalibrationSample> estimation = estimation_samples(samples);
  const std::vector<CalibrationSample> validation = cross_validation_samples(samples);
  auto greedy = extract_dh_model(estimation, camera);
  if (!greedy) return greedy.error();
  auto refined = refine_model(greedy->model, camera, estimation, options);
  if (!refined) return refined.error();
  CalibrationOutcome out{std::move(*greedy), std::move(*refined), {}, {}, std::nullopt, std::nullopt, 0, 0, {}};
  out.greedy_error = model_error(out.greedy.model, camera, estimation);
  out.refined_error = model_error(out.refined.model, camera, estimation);
  if (!validation.empty()) {
    out.greedy_cross_validation = model_error(out.greedy.model, camera, validation);
    out.refined_cross_validation = model_error(out.refined.model, camera, validation);
  }
  out.estimation_samples = estimation.size();
  out.cross_validation_samples = validation.size();
  out.integrity = calibration_integrity(out);
  return out;
}

CalibrationProcedure::CalibrationProcedure(const CalibrationPlanOptions& options, const geometry::CameraModel& camera)
    : plan_(calibration_plan(options)), camera_(camera) {
  samples_.reserve(plan_.size());
}

std::optional<CalibrationRequest> CalibrationProcedure::next() const {
  if (complete()) return std::nullopt;
  return plan_[samples_.size()];
}

void CalibrationProcedure::record(const CalibrationSample& sample) {
  if (complete()) throw std::logic_error("CalibrationProcedure::record: every sample is already recorded");
  if (sample.set != plan_[samples_.size()].set) {
    throw std::logic_error("CalibrationProcedure::record: sample of set " + to_string(sample.set) +
                           " where the plan asks for " + to_string(plan_[samples_.size()].set));
  }
  samples_.push_back(sample);
}

FitResult<CalibrationOutcome> CalibrationProcedure::finish(const RefinementOptions& options) const {
  if (!complete()) {
    return FitError{FitErrc::kTooFewPoints, "calibration: " + std::to_string(samples_.size()) + " of " +
                                                std::to_string(plan_.size()) + " samples recorded"};
  }
  return run_calibration(samples_, camera_, options);
}

namespace {

json transform_json(const Eigen::Isometry3d& T) {
  const auto e = geometry::euler_from_rotation(T.linear());
  const Eigen::Vector3d t = T.translation();
  return {{"alpha_rad", e.alpha_rad}, {"beta_rad", e.beta_rad}, {"gamma_rad", e.gamma_rad},
          {"t_m", {t.x(), t.y(), t.z()}}};
}

json statistics_json(const ErrorStatistics& s) {
  return {{"mean_m", s.mean_m}, {"sigma_m", s.sigma_m}, {"count", s.count}};
}

json tool_errors_json(const ToolErrors& e) {
  return {{"edm", statistics_json(e.edm)}, {"camera", statistics_json(e.camera)},
          {"compound", statistics_json(e.compound)}};
}

json names(const std::vector<int>& indices) {
  json out = json::array();
  for (int i : indices) out.push_back(std::string(calibration_parameter_name(i)));
  return out;
}

json stage_errors(const ModelError& estimation, const std::optional<ModelError>& validation) {
  json out = {{"estimation", model_error_json(estimation)}};
  out["cross_validation"] = validation ? model_error_json(*validation) : json(nullptr);
  return out;
}

}  // namespace

json instrument_model_json(const geometry::DhModel& model) {
  json links = json::array();
  for (const auto& l : model.links()) {
    links.push_back({{"d_m", l.d_m}, {"gamma_offset_rad", l.gamma_offset_rad}, {"a_m", l.a_m}, {"alpha_rad", l.alpha_rad}});
  }
  return {{"model", "dh"},
          {"links", links},
          {"base", transform_json(model.T_base_frame1())},
          {"edm_tool", transform_json(model.T_frame3_edm())},
          {"camera_tool", transform_json(model.T_frame3_cam())}};
}

json model_error_json(const ModelError& error) {
  return {{"method_a", tool_errors_json(error.method_a)}, {"method_b", tool_errors_json(error.method_b)}};
}

json calibration_result_json(const CalibrationOutcome& o) {
  const auto& model = o.refined.model;
  json dh = json::array();
  for (const auto& l : model.links()) {
    dh.push_back({{"alpha", l.alpha_rad}, {"a", l.a_m}, {"gamma_offset", l.gamma_offset_rad}, {"d", l.d_m}});
  }
  const auto& id = o.refined.identifiability;
  return {
      {"dh", dh},
      {"base", transform_json(model.T_base_frame1())},
      {"tool_edm", transform_json(model.T_frame3_edm())},
      {"tool_cam", transform_json(model.T_frame3_cam())},
      {"errors",
       {{"greedy", stage_errors(o.greedy_error, o.greedy_cross_validation)},
        {"refined", stage_errors(o.refined_error, o.refined_cross_validation)}}},
      {"refinement",
       {{"parameters", kCalibrationParameterCount},
        {"rank", id.rank},
        {"unidentifiable", names(id.redundant)},
        {"at_bound", names(o.refined.at_bound)},
        {"iterations", o.refined.iterations},
        {"function_evaluations", o.refined.function_evaluations},
        {"status", o.refined.status},
        {"converged", o.refined.converged},
        {"initial_rms_m", o.refined.initial_rms_m},
        {"final_rms_m", o.refined.final_rms_m},
        {"covariance", o.refined.covariance ? parameter_covariance_json(*o.refined.covariance) : json(nullptr)}}},
      {"samples", {{"estimation", o.estimation_samples}, {"cross_validation", o.cross_validation_samples}}},
      {"instrument_model", instrument_model_json(model)},
      {"integrity", integrity_json(o.integrity)},
  };
}

}  // namespace tachy::core
