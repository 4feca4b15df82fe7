// SPDX-License-Identifier: Apache-2.0
// The instrument model the controller applies to raw readings (Hz, V, slope
// distance): where the EDM beam starts and points for an encoder reading, so
// that every reported point and every aimed direction is corrected on the
// device.
//
// Two kinds: the identity, the nominal spherical model of thesis eqn. 4.4
// (geometry/spherical.hpp, exactly, not a DH chain equal to it up to
// rounding); and a DH chain (geometry/dh_chain.hpp), typically the one
// calibrate.dh extracted, whose EDM tool gives the point IP_DIST of eqn. 3.38
// at the reading. Frames: the instrument frame of eqn. 4.4 (x east, y north
// at Hz 0, z up), which is the base frame of the chain.
//
// The inverse (aiming) gives the encoder readings at which the corrected line
// of sight points along a requested direction or passes through a requested
// point. The chain has no closed form inverse, so it is iterated.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <variant>

#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/point_transfer.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

/// Why an aim could not be solved: a stable reason and a sentence.
struct AimError {
  std::string reason;  ///< "no_convergence", "target_at_origin", "invalid_input", …
  std::string message;
};

/// Encoder readings (face I unless the chain cannot reach the direction
/// there) that put the corrected line of sight where it was asked.
struct AimSolution {
  double hz_rad = 0.0;  ///< [0, 2π)
  double v_rad = 0.0;
  /// Angle between the corrected line of sight at the solution and the
  /// requested direction (direction aims), or the target's distance from
  /// the beam in metres (point aims): what the iteration left.
  double residual = 0.0;
  int iterations = 0;
};

using AimResult = std::variant<AimSolution, AimError>;

class InstrumentModel {
 public:
  /// The identity: eqn. 4.4.
  InstrumentModel() = default;
  /// A DH chain (already validated by its constructor).
  explicit InstrumentModel(geometry::DhModel chain) : chain_(std::move(chain)) {}

  bool is_identity() const { return !chain_.has_value(); }
  const std::optional<geometry::DhModel>& chain() const { return chain_; }

  /// The point of a reading in the instrument frame: eqn. 4.4 for the
  /// identity, M_{B,EDM}(Hz, V)·[0 0 d 1]ᵀ (eqn. 3.38) for a chain.
  Eigen::Vector3d point(const geometry::Polar& reading) const;
  /// Where the EDM beam leaves the instrument at a reading (the origin for the identity).
  Eigen::Vector3d beam_origin(double hz_rad, double v_rad) const;
  /// Unit vector of the corrected line of sight at a reading.
  Eigen::Vector3d line_of_sight(double hz_rad, double v_rad) const;

  /// The readings whose corrected line of sight is parallel to the direction
  /// (hz, v) of eqn. 4.4, in the face v names: face I for v ∈ [0, π], face II
  /// for v ∈ (π, 2π) (the same direction as (hz − π, 2π − v)). The identity answers (hz, v)
  /// itself; a chain is solved by Gauss–Newton on the direction's three
  /// components from the nominal answer.
  AimResult aim_direction(double hz_rad, double v_rad) const;
  /// The readings whose corrected beam passes through a point of the
  /// instrument frame (face I): eqn. 4.8 for the identity, IK_EDM
  /// (geometry::ik_edm) for a chain.
  AimResult aim_point(const Eigen::Vector3d& p_instrument) const;

 private:
  std::optional<geometry::DhModel> chain_;
};

/// Largest angle an aim may leave between the corrected line of sight and the
/// requested direction: 1e-12 rad is 1 nm at 1 km, far below any encoder
/// (the finest read 0.1″ ≈ 5e-7 rad), and above double rounding of unit vectors.
inline constexpr double kAimDirectionToleranceRad = 1e-12;

}  // namespace tachy::core
