// SPDX-License-Identifier: Apache-2.0
// The servo timing model both the simulator and the TSP cost use: each axis
// accelerates at a constant rate to its top speed, cruises, and decelerates
// (a trapezoidal velocity profile; a triangle when the move is too short to
// reach top speed). Both axes move at once, so a slew takes as long as its
// slower axis, plus the time the servo needs to settle.
#pragma once

#include <chrono>

namespace tachy::hal {

struct AxisLimits {
  double max_speed_rad_s = 0.0;  ///< > 0
  double acceleration_rad_s2 = 0.0;  ///< > 0
};

struct ServoModel {
  AxisLimits hz;
  AxisLimits v;
  std::chrono::duration<double> settle_time{0.0};
};

/// Seconds one axis needs to turn by |angle_rad| from rest to rest.
double axis_move_time_s(const AxisLimits& axis, double angle_rad);

/// Seconds for a slew by (d_hz, d_v), both axes at once, including settle.
/// d_hz should already be the shortest way round (see angle_difference).
double slew_time_s(const ServoModel& servo, double d_hz_rad, double d_v_rad);

}  // namespace tachy::hal
