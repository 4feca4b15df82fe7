// SPDX-License-Identifier: Apache-2.0
// The operation deadlines of the simulated instrument, derived from its
// profile's own timing (PROTOCOL.md §8 lists the figures of the built-ins).
#pragma once

#include "tachy/app/controller.hpp"
#include "tachy/hal/instrument.hpp"
#include "tachy/sim/instrument_profile.hpp"

namespace tachy::app {

/// Longest deadline any operation gets: a day. Saturating here keeps every
/// conversion to milliseconds (and the timer arithmetic after it) far from
/// the overflow of hal::Timeout's 64-bit count.
inline constexpr double kMaxDeadlineS = 86'400.0;

/// seconds as a deadline: rounded up to whole milliseconds, clamped to
/// [0, kMaxDeadlineS]; NaN gives the maximum (an unknown duration must not
/// become an instant timeout).
hal::Timeout saturating_timeout(double seconds);

/// Deadlines from the instrument's own timing: the longest slew (half a turn
/// on both axes), the slowest EDM mode, the slower of query and laser, and the
/// capture time, each doubled with a 3 s margin for link latency, so that only
/// an instrument that stopped answering runs into them. A capture also gets
/// at least the 30 s of OperationDeadlines' default, for rendering time.
OperationDeadlines simulator_deadlines(const sim::InstrumentProfile& profile);

}  // namespace tachy::app
