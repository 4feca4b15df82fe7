// SPDX-License-Identifier: Apache-2.0
// The one converter between instrument polar coordinates (Hz, V, d) and the
// instrument frame. Every module uses it; nothing re-derives the formula.
//
// Frame: x = d·sinV·sinHz, y = d·sinV·cosHz, z = d·cosV (thesis eqn. 4.4), i.e.
// x east, y north (Hz = 0), z up; Hz clockwise seen from above, V a zenith angle.
#pragma once

#include <Eigen/Core>

namespace tachy::geometry {

/// A direction and distance as the instrument reports it, in face I.
struct Polar {
  double hz_rad = 0.0;      ///< horizontal angle, [0, 2π), clockwise from y
  double v_rad = 0.0;       ///< zenith angle, [0, π] in face I
  double distance_m = 0.0;  ///< slope distance, ≥ 0
};

/// Thesis eqn. 4.4 (the simplified model G).
Eigen::Vector3d xyz_from_polar(const Polar& p);

/// Unit vector of the line of sight for (Hz, V).
Eigen::Vector3d direction_from_angles(double hz_rad, double v_rad);

/// Thesis eqn. 4.8 in its atan2 form (the inverse F). Hz is returned in
/// [0, 2π) as instruments report it (eqn. 4.9 states [−π, π); wrap_pi maps
/// between them). At the origin all three are 0; on the z axis Hz is 0.
Polar polar_from_xyz(const Eigen::Vector3d& p_instrument);

/// Face II reading of the same direction: Hz ± π, 2π − V.
Polar to_other_face(const Polar& p);

/// Face I equivalent of any reading (V folded into [0, π]).
Polar to_face_one(const Polar& p);

}  // namespace tachy::geometry
