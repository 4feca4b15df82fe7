// SPDX-License-Identifier: Apache-2.0
#include "tachy/hal/axis_motion.hpp"

#include <algorithm>
#include <cmath>

namespace tachy::hal {

double axis_move_time_s(const AxisLimits& axis, double angle_rad) {
  const double distance = std::abs(angle_rad);
  if (distance == 0.0) return 0.0;
  const double v_max = axis.max_speed_rad_s;
  const double a = axis.acceleration_rad_s2;
  // Accelerating to v_max and back down covers v_max²/a.
  const double ramp_distance = v_max * v_max / a;
  if (distance <= ramp_distance) return 2.0 * std::sqrt(distance / a);  // triangle
  return 2.0 * v_max / a + (distance - ramp_distance) / v_max;           // trapezoid
}

double slew_time_s(const ServoModel& servo, double d_hz_rad, double d_v_rad) {
  const double move = std::max(axis_move_time_s(servo.hz, d_hz_rad), axis_move_time_s(servo.v, d_v_rad));
  if (move == 0.0) return 0.0;
  return move + servo.settle_time.count();
}

}  // namespace tachy::hal
