// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/instrument_json.hpp"

#include <algorithm>
#include <cmath>

#include "tachy/core/measurement_integrity.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::app {

namespace {

nlohmann::json xyz_json(const Eigen::Vector3d& p) { return {{"x", p.x()}, {"y", p.y()}, {"z", p.z()}}; }

nlohmann::json fault_json(const hal::Error& error) {
  return {{"code", hal::to_string(error.code)}, {"message", error.message}};
}

}  // namespace

nlohmann::json angles_json(const hal::Angles& angles) { return {{"hz", angles.hz_rad}, {"v", angles.v_rad}}; }

nlohmann::json move_json(const AimedMove& aimed) {
  const hal::MoveResult& moved = aimed.moved;
  nlohmann::json out = angles_json(moved.reached);
  out["instrument_time_s"] = std::chrono::duration<double>(moved.instrument_duration).count();
  out["model_id"] = aimed.model->id;
  const geometry::Polar sight =
      geometry::polar_from_xyz(aimed.model->model.line_of_sight(moved.reached.hz_rad, moved.reached.v_rad));
  out["line_of_sight"] = {{"hz", sight.hz_rad}, {"v", sight.v_rad}};
  return out;
}

nlohmann::json measurement_json(const core::JournalRecord& r) {
  nlohmann::json out = {{"id", r.id},
                        {"time_utc", r.time_utc},
                        {"mode", hal::to_string(r.edm_mode)},
                        {"hz", r.hz_rad},
                        {"v", r.v_rad},
                        {"d", r.distance_m},
                        {"point", xyz_json(r.p_instrument)},
                        {"flags", r.quality_flags},
                        {"code", nullptr},
                        {"model_id", r.model_id.value_or("identity")}};
  if (r.p_cad) out["point_cad"] = xyz_json(*r.p_cad);
  if (r.job_id) out["job_id"] = *r.job_id;
  if (r.instrument_code) out["code"] = {{"value", r.instrument_code->value}, {"name", r.instrument_code->name}};
  return out;
}

nlohmann::json shot_json(const RecordedShot& shot) {
  nlohmann::json out = measurement_json(shot.record);
  out["instrument_time_s"] = std::chrono::duration<double>(shot.raw.instrument_duration).count();
  const Eigen::Matrix3d& c = shot.model_covariance;
  nlohmann::json rows = nlohmann::json::array();
  for (int r = 0; r < 3; ++r) rows.push_back({c(r, 0), c(r, 1), c(r, 2)});
  out["model_covariance"] = std::move(rows);
  out["model_sigma_m"] = std::sqrt(std::max(0.0, c.trace()));
  return out;
}

nlohmann::json measure_json(const RecordedShot& shot) {
  nlohmann::json out = shot_json(shot);
  const auto integrity = core::measurement_integrity(shot.raw.flags);
  out["integrity"] = core::integrity_json(integrity);
  if (!integrity.good()) out["advice"] = core::measurement_advice(shot.raw.flags);
  return out;
}

nlohmann::json status_json(const core::State& state, bool registered) {
  nlohmann::json status = {{"state", core::state_name(state)}, {"registered", registered}};
  if (const auto* job = std::get_if<core::JobRunning>(&state)) status["job_id"] = job->job_id;
  if (const auto* fault = std::get_if<core::Fault>(&state)) {
    status["fault"] = fault_json(fault->error);
    status["fault"]["waiting_for_link"] = fault->waiting_for_link;
  }
  if (const auto* op = std::get_if<core::Operating>(&state)) status["operation"] = op->operation;
  return status;
}

nlohmann::json stop_json(const StopResult& stopped) {
  nlohmann::json out = {{"state", core::state_name(stopped.state)},
                        {"cancelled_queued_jobs", stopped.cancelled_queued_jobs}};
  if (const auto* fault = std::get_if<core::Fault>(&stopped.state)) out["fault"] = fault_json(fault->error);
  return out;
}

nlohmann::json job_ticket_json(const JobTicket& ticket) {
  return {{"job_id", ticket.job_id}, {"kind", ticket.kind}, {"total", ticket.total}};
}

}  // namespace tachy::app
