// SPDX-License-Identifier: Apache-2.0
// The JSON Schemas of the protocol's shared object shapes (the ones
// app/instrument_json.hpp and core make) and of the events, and the whole
// schema document system.schema answers with. Each method's own params and
// result schemas are given where the method is registered (methods_*.cpp).
#pragma once

#include <nlohmann/json.hpp>

#include "tachy/app/server.hpp"
#include "tachy/protocol/json_schema.hpp"

namespace tachy::app {

/// {hz, v}: the $defs name "angles", and the others below.
namespace shape {
inline constexpr const char* kXyz = "xyz";
inline constexpr const char* kAngles = "angles";
inline constexpr const char* kMeasurement = "measurement";
inline constexpr const char* kStatus = "status";
inline constexpr const char* kJobStatus = "job_status";
inline constexpr const char* kJobTicket = "job_ticket";
inline constexpr const char* kJobError = "job_error";
inline constexpr const char* kIntegrity = "integrity";
inline constexpr const char* kJournalRecord = "journal_record";
inline constexpr const char* kJournalIssue = "journal_issue";
inline constexpr const char* kPose = "pose";
}  // namespace shape

/// Schemas used by the registrations of more than one method, or too long
/// to stand beside one.
nlohmann::json edm_mode_schema();
/// An optional param `schema` (null means "not given", PROTOCOL.md §1.2).
nlohmann::json optional_param(nlohmann::json schema);
/// instrument_json.hpp's measurement_json, shot_json and measure_json in one
/// (the shared shape "measurement"): instrument_time_s, model_covariance and
/// model_sigma_m (a shot), integrity and advice (instrument.measure) are
/// present where those add them.
/// `also_required` adds members (or makes optional ones required) for a
/// measurement listed in a larger answer, such as a scan's points.
nlohmann::json measurement_schema(const protocol::schema::Members& also_required = {});
nlohmann::json instrument_info_schema();
nlohmann::json capture_schema();
nlohmann::json stop_result_schema();
nlohmann::json move_result_schema();

/// The shared shapes, $defs name → schema.
nlohmann::json protocol_shapes();

/// {event method: {description, params}} for every notification the daemon sends.
nlohmann::json event_schemas();

/// The document system.schema answers with (protocol/protocol_schema.hpp).
nlohmann::json protocol_schema_document(const MethodTable& methods);

}  // namespace tachy::app
