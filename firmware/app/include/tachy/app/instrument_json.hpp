// SPDX-License-Identifier: Apache-2.0
// The controller's typed results as the protocol shows them (PROTOCOL.md):
// the RPC methods and the event topics turn results into JSON here and
// nowhere else.
#pragma once

#include <memory>
#include <vector>

#include <nlohmann/json.hpp>

#include "tachy/app/shot_recorder.hpp"
#include "tachy/core/journal_record.hpp"
#include "tachy/core/state_machine.hpp"
#include "tachy/hal/types.hpp"

namespace tachy::app {

/// What instrument.stop leaves behind.
struct StopResult {
  core::State state;
  std::vector<core::JobId> cancelled_queued_jobs;
};

/// instrument.move: where the axes ended, and the model that aimed them.
struct AimedMove {
  hal::MoveResult moved;
  std::shared_ptr<const core::InstalledModel> model;  ///< never null
};

/// A job accepted into the queue.
struct JobTicket {
  core::JobId job_id = 0;
  std::string kind;
  std::size_t total = 0;
};

/// {hz, v} in radians.
nlohmann::json angles_json(const hal::Angles& angles);
/// instrument.move: the encoder reading reached, the instrument time it took,
/// the model's id and its corrected line of sight there as {hz, v} of eqn. 4.4.
nlohmann::json move_json(const AimedMove& aimed);
/// instrument.info's answer is app/instrument_info_json.hpp's.
/// A journalled measurement (instrument.measure, event.measurements, a scan's points).
nlohmann::json measurement_json(const core::JournalRecord& record);
/// measurement_json with the shot's instrument_time_s and the model's own covariance of its point.
nlohmann::json shot_json(const RecordedShot& shot);
/// instrument.measure: shot_json with the verdict from the instrument's own
/// warnings; a flagged reading is answered (it was measured), never as good.
nlohmann::json measure_json(const RecordedShot& shot);
/// system.status and event.state.
nlohmann::json status_json(const core::State& state, bool registered);
nlohmann::json stop_json(const StopResult& stopped);
nlohmann::json job_ticket_json(const JobTicket& ticket);

}  // namespace tachy::app
