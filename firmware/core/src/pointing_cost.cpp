// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/pointing_cost.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

double slew_cost_s(const hal::ServoModel& servo, const Direction& a, const Direction& b) {
  const double d_hz = geometry::angle_difference(b.hz_rad, a.hz_rad);
  return hal::slew_time_s(servo, d_hz, b.v_rad - a.v_rad);
}

double great_circle_rad(const Direction& a, const Direction& b) {
  const auto u = geometry::direction_from_angles(a.hz_rad, a.v_rad);
  const auto w = geometry::direction_from_angles(b.hz_rad, b.v_rad);
  return std::atan2(u.cross(w).norm(), u.dot(w));
}

}  // namespace tachy::core
