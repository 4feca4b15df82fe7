// SPDX-License-Identifier: Apache-2.0
// calibrate.*: instrument model extraction and refinement (thesis ch. 3–4) as
// a job. The body drives core::CalibrationProcedure: move to each planned
// direction, record the instrument's own point transfer functions there,
// then extract, evaluate and refine (pure core code, run inline: it takes
// milliseconds, see docs/results.md).
//
// The samples are what any client of the instrument observes through the
// HAL: the encoder reading the move returned, and IP_DIST and IP_IMG (Table
// 3.2) as the instrument answers them at its current pose
// (hal::Instrument::async_point_at_distance / async_point_at_pixel). The
// simulator answers them with its profile's kinematics where its servo really
// stopped; the GeoCOM driver with eqn. 4.4 at the angles the instrument
// reports (its device's API as the thesis found it, Table 4.3 e_simplified),
// so the extraction recovers what that interface is. The camera comes from
// the instrument's description (async_info).
#include <fmt/core.h>
#include <array>
#include <boost/asio/awaitable.hpp>
#include <chrono>
#include <utility>
#include <variant>

#include "tachy/app/instrument_json.hpp"
#include "tachy/app/method_schemas.hpp"
#include "tachy/app/methods.hpp"
#include "tachy/app/procedure_runner.hpp"
#include "tachy/app/protocol_shapes.hpp"
#include "tachy/app/rpc_errors.hpp"
#include "tachy/app/session.hpp"
#include "tachy/app/utc_time.hpp"
#include "tachy/core/calibration_integrity.hpp"
#include "tachy/core/calibration_procedure.hpp"
#include "tachy/protocol/json_schema.hpp"
#include "tachy/protocol/params.hpp"

namespace tachy::app {

namespace calibrate_detail {

namespace asio = boost::asio;

geometry::CameraModel to_camera_model(const hal::CameraIntrinsics& k) {
  return geometry::CameraModel(geometry::CameraIntrinsics{k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.width_px, k.height_px});
}

Eigen::Vector3d to_vector(const hal::BasePoint& p) { return {p.x_m, p.y_m, p.z_m}; }

/// The five points of one sample (calibration_plan.hpp) through the HAL's
/// transfer functions at the pose the move reached: the sample, or the
/// error that ends the job.
/// An error of one transfer-function call, with the call named (the loop adds the sample).
hal::Error named(hal::Error error, const std::string& call) {
  error.message = call + ": " + error.message;
  return error;
}

/// The instrument's point transfer functions at the pose the move reached
/// (IP_DIST at both distances, IP_IMG at the three pixels), recorded with
/// the encoder reading of the move as the control values.
asio::awaitable<hal::Result<core::CalibrationSample>> record(JobContext& job, const core::CalibrationRequest& request,
                                                             const hal::Angles& reached,
                                                             const geometry::CameraModel& camera) {
  core::CalibrationSample s;
  s.set = request.set;
  s.q = geometry::JointAngles{reached.hz_rad, reached.v_rad};
  const auto pixels = core::calibration_pixels(camera);
  const std::array<std::pair<Eigen::Vector3d*, double>, 2> distances{
      {{&s.edm_near, core::kCalibrationNearDistanceM}, {&s.edm_far, core::kCalibrationFarDistanceM}}};
  for (const auto& [out, d] : distances) {
    auto point = co_await job.point_at_distance(d);
    if (!point) co_return named(point.error(), fmt::format("IP_DIST at {} m", d));
    *out = to_vector(point.value());
  }
  const std::array<Eigen::Vector3d*, 3> rays{&s.cam_principal, &s.cam_u, &s.cam_v};
  for (std::size_t i = 0; i < rays.size(); ++i) {
    auto point = co_await job.point_at_pixel(pixels[i].x(), pixels[i].y(), core::kCalibrationCameraRayLengthM);
    if (!point) co_return named(point.error(), fmt::format("IP_IMG at pixel ({}, {})", pixels[i].x(), pixels[i].y()));
    *rays[i] = to_vector(point.value());
  }
  co_return s;
}

/// Installs the refined model as the controller's instrument model, its
/// origin this job; the JobError when it could not be written.
std::optional<JobError> install_refined(JobContext& job, Services& services, const core::CalibrationOutcome& outcome,
                                        nlohmann::json& result) {
  core::ModelOrigin origin;
  origin.source = "calibrate.dh";
  origin.job_id = job.id();
  origin.installed_utc = utc_now_iso8601();
  origin.residuals = result["errors"];
  if (auto error = services.models.install(
          core::installed_chain(outcome.refined.model, std::move(origin), outcome.refined.covariance))) {
    return JobError{"install_failed",
                    "the model is good but was not installed: " + *error + "; the previous model stays in force",
                    {{"calibration", result}}};
  }
  services.controller.set_instrument_model(services.models.current());
  result["installed_model"] = {{"id", services.models.current()->id}, {"file", services.models.path().string()}};
  return std::nullopt;
}

JobBody calibration_body(core::CalibrationPlanOptions options, bool install, Services& services) {
  return [options, install, &services](JobContext& job) -> asio::awaitable<JobOutcome> {
    auto info = co_await job.info();
    if (job.ended()) co_return *job.ended();
    if (!info) co_return job_error_from(info.error(), "instrument info");
    std::optional<geometry::CameraModel> camera;
    try {
      if (info.value().camera) camera = to_camera_model(*info.value().camera);
    } catch (const std::invalid_argument& e) {
      co_return JobError{"not_supported", std::string("the instrument's camera intrinsics are invalid: ") + e.what()};
    }
    if (!camera) {
      co_return JobError{"not_supported", "calibrate.dh needs a telescope camera (IP_IMG, thesis eqn. 3.6)"};
    }
    core::CalibrationProcedure procedure(options, *camera);
    ProcedureSteps<core::CalibrationRequest, core::CalibrationSample> steps;
    steps.next = [&] { return procedure.next(); };
    steps.shoot =
        [&](const core::CalibrationRequest& request) -> asio::awaitable<hal::Result<core::CalibrationSample>> {
      auto moved = co_await job.move(core::Direction{request.command.phi_rad, request.command.theta_rad});
      if (!moved) co_return moved.error();
      co_return co_await record(job, request, moved.value().reached, *camera);
    };
    steps.record = [&](const core::CalibrationSample& sample) { procedure.record(sample); };
    steps.progress = [&] { return std::pair{procedure.recorded(), procedure.total()}; };
    steps.describe = [&](const core::CalibrationRequest& request) {
      return fmt::format("sample {} (hz {:.6f}, v {:.6f})", procedure.recorded(), request.command.phi_rad,
                         request.command.theta_rad);
    };
    auto stopped = co_await run_procedure(job, std::move(steps));
    if (stopped) co_return *stopped;
    const auto started = std::chrono::steady_clock::now();
    auto outcome = procedure.finish();
    const double compute_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
    if (!outcome) {
      co_return JobError{"calibration_failed", outcome.error().message,
                         {{"reason", std::string(geometry::to_string(outcome.error().code))}}};
    }
    nlohmann::json result = core::calibration_result_json(*outcome);
    result["ip_source"] = "hal_transfer_functions";
    if (!outcome->integrity.good()) {
      co_return JobError{"calibration_unreliable",
                         "the extracted model failed its integrity checks (" +
                             core::failure_summary(outcome->integrity) + ")",
                         {{"integrity", result["integrity"]},
                          {"failed", result["integrity"]["failed"]},
                          {"advice", core::calibration_advice(outcome->integrity)},
                          {"calibration", result}}};
    }
    result["compute_s"] = compute_s;
    result["instrument_time_s"] = job.instrument_time_s();
    if (install) {
      if (auto failed = install_refined(job, services, *outcome, result)) co_return *failed;
    }
    co_return result;
  };
}

}  // namespace calibrate_detail

void register_calibrate_methods(MethodTable& methods, Services& services) {
  auto& controller = services.controller;
  Services* shared = &services;
  methods.add({"calibrate.dh",
               "instrument model extraction and refinement (thesis ch. 3-4) {samples_per_joint?, "
               "cross_validation_hz_steps?, cross_validation_v_steps?, install?} -> {job_id}; install: true makes the "
               "refined model the controller's instrument model",
               true, true},
              {calibrate_dh_params_schema(), protocol::schema::ref(shape::kJobTicket)},
              [&controller, shared](const nlohmann::json& params,
                                    Session&) -> boost::asio::awaitable<protocol::Outcome> {
                protocol::ParamReader p{params};
                core::CalibrationPlanOptions options;
                const auto max_samples = static_cast<std::int64_t>(core::kMaxCalibrationSamplesPerJoint);
                const auto max_steps = static_cast<std::int64_t>(core::kMaxCalibrationGridSteps);
                if (auto n = p.optional_integer("samples_per_joint",
                                                static_cast<std::int64_t>(core::kMinCalibrationSamplesPerJoint),
                                                max_samples)) {
                  options.samples_per_joint = static_cast<std::size_t>(*n);
                }
                if (auto n = p.optional_integer("cross_validation_hz_steps", 0, max_steps)) {
                  options.cross_validation_hz_steps = static_cast<std::size_t>(*n);
                }
                if (auto n = p.optional_integer("cross_validation_v_steps", 0, max_steps)) {
                  options.cross_validation_v_steps = static_cast<std::size_t>(*n);
                }
                const bool install = p.optional_boolean("install").value_or(false);
                if (auto failure = p.finish()) co_return *failure;
                if (auto error = core::check_plan_options(options)) {
                  co_return protocol::RpcFailure::rpc(
                      protocol::RpcError::invalid_params, "params." + error->field + ": " + error->message,
                      {{"errors", {{{"field", "params." + error->field}, {"reason", error->message}}}}});
                }
                const std::size_t total = core::calibration_plan(options).size();
                co_return to_outcome(controller.submit_job("calibrate.dh", params, total,
                                                           calibrate_detail::calibration_body(options, install,
                                                                                              *shared)),
                                     job_ticket_json);
              });
}

}  // namespace tachy::app
