// SPDX-License-Identifier: Apache-2.0
// How expensive it is to turn the telescope from one direction to another:
// the cost the measurement-order planner (TSP) minimises.
#pragma once

#include "tachy/hal/axis_motion.hpp"

namespace tachy::core {

struct Direction {
  double hz_rad = 0.0;
  double v_rad = 0.0;
};

/// Seconds the instrument needs to slew from a to b and settle: both axes move
/// at once, Hz the shorter way round, so the slower axis decides.
double slew_cost_s(const hal::ServoModel& servo, const Direction& a, const Direction& b);

/// Central angle between the two lines of sight, in radians (thesis eqn. 6.9
/// with r = 1, written for zenith angles and evaluated in its well-conditioned
/// atan2 form so that tiny separations keep their precision).
double great_circle_rad(const Direction& a, const Direction& b);

}  // namespace tachy::core
