// SPDX-License-Identifier: Apache-2.0
// A corner measurement as a pure procedure: given the readings so far it says
// where to shoot next, or gives the result. The device job (firmware/app,
// methods_corner.cpp) drives it through the state machine and the HAL;
// tachy-lab drives the very same code in a plain loop on the simulator.
//
//   auto created = CornerProcedure::create(options);   // or a CornerFailure
//   CornerProcedure& p = std::get<CornerProcedure>(created);
//   for (;;) {
//     auto step = p.next();
//     if (auto* shot = std::get_if<CornerRequest>(&step)) { p.feed(measure(shot->direction)); continue; }
//     … CornerResult or CornerFailure: done
//   }
//
// Flow per method (thesis 5.1.1.1, 5.1.2.1, 5.1.3.1, 5.1.4.1):
//  - with a face (always for direct and automatic support): three probes just
//    inside the corner and one shot across each of its edges
//    (corner_support_plan.hpp), then
//  - direct: one shot at the target;
//  - explicit support directions: those;
//  - nearby / support_point: one shot at the nearby point;
//  - support_line / support_plane: N shots in the ROI, LS fit, planarity check;
//    support_line with automatic support then one check shot on its line next
//    to the corner, not in the fit (corner_check_shot.hpp);
//  - robust_plane: N shots in the neighbourhood (and N at twice its radius when
//    no plane dominates it), RANSAC, the consensus' points on the flat part of
//    the face (corner_flat_part.hpp), LS refit on those;
//  - support_point after probes: eqn. 5.2's range difference goes into the
//    covariance as a Type B term (corner_estimate.hpp, support_point_bias);
//  - robust_line: a cross profile finds where the face is straight (a fillet
//    is not), then N shots along the edge there, RANSAC + LS refit;
//  - nearby after probes: the nearby point moved back to the corner along the
//    face (point_on_face);
//  - finally the integrity checks (corner_integrity.hpp): a corner that fails
//    them ends as a CornerFailure (mixed_target, face_mismatch,
//    surface_not_planar) with the verdict in its data.
#pragma once

#include <cstddef>
#include <deque>
#include <optional>
#include <variant>
#include <vector>

#include "tachy/core/corner_method.hpp"
#include "tachy/core/corner_support_plan.hpp"

namespace tachy::core {

/// Measure here next.
struct CornerRequest {
  Direction direction;
  CornerShotRole role = CornerShotRole::support;
};

using CornerStep = std::variant<CornerRequest, CornerResult, CornerFailure>;

class CornerProcedure {
 public:
  /// Validates the options (finite target with V in (0.01, π − 0.01), counts,
  /// radii, a face where automatic support is needed); a CornerFailure with
  /// code "invalid_options" names the field otherwise.
  static std::variant<CornerProcedure, CornerFailure> create(CornerOptions options);

  /// The next request, or the final result/failure. Repeated calls without
  /// feed() return the same request.
  CornerStep next();
  /// The reading of the last request; nullopt when the EDM found no target.
  /// Precondition: next() returned a CornerRequest.
  void feed(const std::optional<CornerObservation>& reading);

  /// Shots planned so far plus those still to be planned (for progress).
  std::size_t expected_shots() const;
  const std::vector<CornerShot>& shots() const { return shots_; }
  const CornerOptions& options() const { return options_; }

 private:
  enum class Phase { probes, measuring, profile, line, done };

  explicit CornerProcedure(CornerOptions options);
  void plan_initial();
  /// Called when the queue ran dry: plans the next stage or finishes.
  void advance();
  void plan_after_probes();
  /// The user's support directions (or nearby direction), in order.
  void queue_explicit_support();
  void plan_line_after_profile();
  void finish();
  void fail(CornerFailure failure);
  void queue(const FacePoints& points, CornerShotRole role);
  std::vector<std::size_t> successful(CornerShotRole role, std::size_t from = 0) const;
  /// The RANSAC consensus among the given shots (shot indices, ascending).
  std::vector<std::size_t> consensus(const std::vector<std::size_t>& shots) const;
  /// robust_plane: the shots of a consensus on the face's flat part
  /// (corner_flat_part.hpp), ascending.
  std::vector<std::size_t> flat_part(const std::vector<std::size_t>& shots) const;
  /// Where shot i was aimed: its distance from the nearer of the corner's two
  /// edges (face coordinates, metres).
  double edge_distance_of(std::size_t i) const;
  /// Support shots aimed (found a target or not) among the first `end` shots.
  std::size_t support_shots_before(std::size_t end) const;

  CornerOptions options_;
  Phase phase_ = Phase::probes;
  std::deque<CornerRequest> queue_;
  std::vector<CornerShot> shots_;
  std::optional<FaceModel> face_;
  std::optional<CornerStep> final_;
  std::size_t support_count_ = 0;
  double profile_x_a_m_ = 0.0;       ///< robust_line: where the current cross profile runs
  std::size_t profile_start_ = 0;    ///< robust_line: first shot of the current profile
  /// robust_line: the profile's readings on the straight part of the face.
  std::vector<CornerObservation> profile_straight_;
  /// robust_line: the profile was straight from its first shot on (no sign
  /// of a rounded or chamfered edge).
  bool profile_straight_to_edge_ = false;
  std::optional<std::size_t> ring_start_;  ///< robust_plane: first shot of the second scale
};

}  // namespace tachy::core
