// SPDX-License-Identifier: Apache-2.0
// Wall-clock time stamps for journal records and provenance fields.
#pragma once

#include <string>

namespace tachy::app {

/// Now, as "YYYY-MM-DDTHH:MM:SS.mmmZ" (UTC, milliseconds).
std::string utc_now_iso8601();

}  // namespace tachy::app
