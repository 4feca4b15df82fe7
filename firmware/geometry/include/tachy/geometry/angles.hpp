// SPDX-License-Identifier: Apache-2.0
// Angle constants, normalisation and unit conversion. Radians everywhere on
// interfaces; degrees and gon exist only for people.
#pragma once

#include <numbers>

namespace tachy::geometry {

inline constexpr double kPi = std::numbers::pi;
inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

/// Maps any finite angle to [0, 2π) — the range instruments report Hz in.
double wrap_two_pi(double angle_rad);

/// Maps any finite angle to [−π, π) — the range of φ in thesis eqn. 4.9.
double wrap_pi(double angle_rad);

/// Smallest signed difference a − b, in [−π, π).
double angle_difference(double a_rad, double b_rad);

constexpr double deg_from_rad(double rad) { return rad * 180.0 / kPi; }
constexpr double rad_from_deg(double deg) { return deg * kPi / 180.0; }
constexpr double gon_from_rad(double rad) { return rad * 200.0 / kPi; }
constexpr double rad_from_gon(double gon) { return gon * kPi / 200.0; }
/// Arc seconds, the unit angle accuracies are specified in (1″ = π/648000 rad).
constexpr double rad_from_arcsec(double arcsec) { return arcsec * kPi / 648000.0; }
constexpr double arcsec_from_rad(double rad) { return rad * 648000.0 / kPi; }

}  // namespace tachy::geometry
