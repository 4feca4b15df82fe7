// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/angles.hpp"

#include <cmath>

namespace tachy::geometry {

double wrap_two_pi(double angle_rad) {
  double wrapped = std::fmod(angle_rad, kTwoPi);
  if (wrapped < 0.0) wrapped += kTwoPi;
  // fmod of a tiny negative number plus 2π rounds to exactly 2π.
  if (wrapped >= kTwoPi) wrapped -= kTwoPi;
  return wrapped;
}

double wrap_pi(double angle_rad) {
  double wrapped = wrap_two_pi(angle_rad + kPi) - kPi;
  if (wrapped >= kPi) wrapped -= kTwoPi;
  return wrapped;
}

double angle_difference(double a_rad, double b_rad) { return wrap_pi(a_rad - b_rad); }

}  // namespace tachy::geometry
