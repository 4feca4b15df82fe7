// SPDX-License-Identifier: Apache-2.0
// The JSON Schema of job.result: one shape per job kind, keyed on `kind`.
// A job that ended `done` carries every member of its kind; one that failed
// or was cancelled carries what it had when it ended (PROTOCOL.md §4.5), so
// there the kind's members are optional but keep their types.
#pragma once

#include <nlohmann/json.hpp>

namespace tachy::app {

nlohmann::json job_result_schema();

}  // namespace tachy::app
