// SPDX-License-Identifier: Apache-2.0
// Where to put the nearby and support shots: the automatic choice of support
// directions inside the visible face (thesis 5.3's "future work").
//
// Face coordinates: x_a runs from the corner along its horizontal edge into
// the face, x_b along its vertical edge; both metres on the surface, so
// x_b is the distance from the horizontal edge and x_a from the vertical one.
// Three probe shots just inside the corner measure how many metres of face one
// radian of telescope motion covers along each edge (the foreshortening of an
// oblique face, thesis fig. 5.4) and the range; all later directions follow
// from that local model.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "tachy/core/corner_method.hpp"

namespace tachy::core {

/// Default automatic support counts (the thesis gives none for its MCS).
inline constexpr std::size_t kDefaultLineSupports = 10;
inline constexpr std::size_t kDefaultPlaneSupports = 24;
inline constexpr std::size_t kDefaultRobustLineSupports = 12;
inline constexpr std::size_t kDefaultRobustPlaneSupports = 24;
/// Cross-profile shots of robust_line (across the horizontal edge).
inline constexpr std::size_t kRobustProfileShots = 8;
/// Upper bound on support shots of one corner.
inline constexpr std::size_t kMaxCornerSupports = 200;

std::size_t default_support_count(CornerMethod method);

/// The direction at tangent-plane offsets (a, b) radians from the target,
/// a along the horizontal edge into the face, b along the vertical edge:
/// Hz = Hz₀ + side·a / sin V₀, V = V₀ + side·b.
Direction offset_direction(const Direction& target, const CornerFace& face, double a_rad, double b_rad);

/// The three probe directions: (δ, δ), (2δ, δ), (δ, 2δ) with δ = probe_offset_rad.
std::array<Direction, 3> probe_directions(const CornerOptions& options);

/// The two integrity shots just across the corner's edges, outside the face
/// (corner_integrity.hpp): (2δ, −δ) across the horizontal edge, (−δ, 2δ)
/// across the vertical one, δ = probe_offset_rad.
std::array<Direction, 2> edge_directions(const CornerOptions& options);

struct FaceModel {
  Direction target;
  CornerFace face;
  double distance_m = 0.0;         ///< range of the first probe
  double metres_per_rad_a = 0.0;   ///< face metres per radian along the horizontal edge
  double metres_per_rad_b = 0.0;   ///< … along the vertical edge
  double footprint_radius_m = 0.0; ///< beam footprint at distance_m

  Direction at(double x_a_m, double x_b_m) const;
  /// The inverse of at(): face position (x_a, x_b), metres, of a direction.
  Eigen::Vector2d position_of(const Direction& d) const;
};

/// From the three probe readings in probe_directions() order. nullopt when
/// they do not span the face (coincident readings).
std::optional<FaceModel> face_model_from_probes(const CornerOptions& options,
                                                const std::array<CornerObservation, 3>& probes);

/// Face positions (x_a, x_b), metres.
using FacePoints = std::vector<Eigen::Vector2d>;

/// The nearby / support point (both methods use the same point).
Eigen::Vector2d nearby_point(const CornerOptions& options, const FaceModel& face);
/// Plain support line: along the horizontal edge, one clearance inside it,
/// x_a uniform in [clearance, ROI] (as a user would pick), in ascending x_a.
FacePoints plain_line_points(const CornerOptions& options, const FaceModel& face, std::size_t count);
/// The plain support line's check shot (corner_check_shot.hpp): on the line
/// (one clearance from the horizontal edge, as its supports) as near the
/// vertical edge as the beam footprint allows, one clearance stretched by the
/// face's foreshortening along the edge (metres of face per radian over the
/// range: 1 head-on, larger the more obliquely the face is seen), so that the
/// footprint, elongated the same way, stays inside the face.
Eigen::Vector2d line_check_point(const CornerOptions& options, const FaceModel& face);
/// Plain support plane: uniform in the quarter disc of the ROI, one clearance
/// from both edges.
FacePoints plain_plane_points(const CornerOptions& options, const FaceModel& face, std::size_t count);
/// Robust plane: a deterministic sunflower pattern in the quarter disc of the
/// neighbourhood, ≥ robust clearance from both edges.
FacePoints robust_plane_points(const CornerOptions& options, const FaceModel& face, std::size_t count);
/// Robust plane, second scale: the quarter annulus between the neighbourhood
/// radius and twice it, taken when the neighbourhood alone shows no dominant
/// plane (a fillet leaves only part of it flat).
FacePoints robust_plane_ring_points(const CornerOptions& options, const FaceModel& face, std::size_t count);
/// Robust line, first stage: a profile across the horizontal edge at x_a
/// from the vertical edge, x_b from the clearance to the neighbourhood radius.
FacePoints robust_profile_points(const CornerOptions& options, const FaceModel& face, double x_a_m);
/// Robust line, second stage: along the horizontal edge at distance
/// `edge_distance_m` from it, x_a evenly from the clearance to the neighbourhood radius.
FacePoints robust_line_points(const CornerOptions& options, const FaceModel& face, double edge_distance_m,
                              std::size_t count);

/// Robust clearance in metres at the face's range.
double robust_clearance_m(const CornerOptions& options, const FaceModel& face);
double plain_clearance_m(const CornerOptions& options, const FaceModel& face);

}  // namespace tachy::core
