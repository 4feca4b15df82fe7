// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/spherical.hpp"

#include <cmath>

#include "tachy/geometry/angles.hpp"

namespace tachy::geometry {

Eigen::Vector3d direction_from_angles(double hz_rad, double v_rad) {
  const double sin_v = std::sin(v_rad);
  return {sin_v * std::sin(hz_rad), sin_v * std::cos(hz_rad), std::cos(v_rad)};
}

Eigen::Vector3d xyz_from_polar(const Polar& p) {
  return p.distance_m * direction_from_angles(p.hz_rad, p.v_rad);
}

Polar polar_from_xyz(const Eigen::Vector3d& p) {
  const double horizontal = std::hypot(p.x(), p.y());
  Polar out;
  out.distance_m = p.norm();
  // atan2 keeps full precision near the poles, where acos(z/d) does not.
  out.v_rad = std::atan2(horizontal, p.z());
  out.hz_rad = horizontal > 0.0 ? wrap_two_pi(std::atan2(p.x(), p.y())) : 0.0;
  return out;
}

Polar to_other_face(const Polar& p) {
  return {wrap_two_pi(p.hz_rad + kPi), kTwoPi - p.v_rad, p.distance_m};
}

Polar to_face_one(const Polar& p) {
  const double v = wrap_two_pi(p.v_rad);
  if (v <= kPi) return {wrap_two_pi(p.hz_rad), v, p.distance_m};
  return {wrap_two_pi(p.hz_rad + kPi), kTwoPi - v, p.distance_m};
}

}  // namespace tachy::geometry
