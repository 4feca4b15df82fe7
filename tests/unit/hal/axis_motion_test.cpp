// SPDX-License-Identifier: Apache-2.0
#include "tachy/hal/axis_motion.hpp"

#include <doctest/doctest.h>

#include <cmath>

using namespace tachy::hal;

TEST_CASE("a short move never reaches top speed: triangle profile") {
  const AxisLimits axis{1.0, 2.0};  // ramp covers v²/a = 0.5 rad
  // d = a·t² / 4 for a symmetric triangle ⇒ t = 2·sqrt(d / a)
  CHECK(axis_move_time_s(axis, 0.125) == doctest::Approx(0.5));
  CHECK(axis_move_time_s(axis, -0.125) == doctest::Approx(0.5));
  CHECK(axis_move_time_s(axis, 0.5) == doctest::Approx(1.0));
}

TEST_CASE("a long move cruises: trapezoid profile") {
  const AxisLimits axis{1.0, 2.0};
  // ramps take 2·v/a = 1 s and cover 0.5 rad; the remaining 1.5 rad at 1 rad/s.
  CHECK(axis_move_time_s(axis, 2.0) == doctest::Approx(2.5));
  CHECK(axis_move_time_s(axis, 0.0) == 0.0);
}

TEST_CASE("the profile is continuous where triangle turns into trapezoid") {
  const AxisLimits axis{3.0, 5.0};
  const double knee = 9.0 / 5.0;
  CHECK(axis_move_time_s(axis, knee - 1e-9) == doctest::Approx(axis_move_time_s(axis, knee + 1e-9)));
}

TEST_CASE("slew time is the slower axis plus settle") {
  ServoModel servo{{1.0, 2.0}, {0.5, 2.0}, std::chrono::duration<double>(0.2)};
  const double hz_only = axis_move_time_s(servo.hz, 2.0);
  const double v_only = axis_move_time_s(servo.v, 1.0);
  CHECK(slew_time_s(servo, 2.0, 1.0) == doctest::Approx(std::max(hz_only, v_only) + 0.2));
  CHECK(slew_time_s(servo, 0.0, 0.0) == 0.0);
}
