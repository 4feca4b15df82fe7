// SPDX-License-Identifier: Apache-2.0
// robust_plane: which of the consensus points lie on the flat part of the
// face, away from a rounded, chamfered or broken edge.
//
// Why RANSAC alone is not enough: its band is ±3 σ_d wide, and a rounded edge
// leaves the face gradually — a 30 mm fillet is less than 2.25 mm (3 × the n2
// EDM σ) deep for its first 11 mm. Those points enter the consensus, all on
// one side of the plane, and tilt it; the tilt is extrapolated to the corner
// (thesis Table 5.3's fillet, 0.25π: 6 mm). One such point is
// indistinguishable from noise, a group of them is not.
//
// The test: fit a plane to the half of the points farthest from the edges
// (the "core"), then walk towards the edges in bands of a few points, ordered
// by the distance from the nearer edge. The walk stops at the first band whose
// mean residual lies behind the plane fitted so far by more than
// kFlatBandSigmas standard errors (the band's own range noise projected on the
// normal plus the fitted plane's uncertainty at the band); otherwise the band
// joins and the plane is refitted. One-sided, because a worn, rounded or
// chamfered outer edge only ever removes material; a facet of an uneven face
// that lies in front does not end the flat part. Noise alone stops a walk
// with probability ≈ 0.13 % per band; what a rounded edge leaves in is too
// shallow to move the plane by more than a fraction of σ.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <span>
#include <vector>

namespace tachy::core {

/// Points per band of the walk towards the edges.
inline constexpr std::size_t kFlatBandPoints = 4;
/// A band whose mean residual exceeds this many standard errors is off the plane.
inline constexpr double kFlatBandSigmas = 3.0;

/// points: instrument frame (the station at the origin), metres.
/// edge_distance_m: each point's distance from the nearer of the corner's two
/// edges (face coordinates, corner_support_plan.hpp). range_sigma_m: each
/// point's EDM standard uncertainty. Returns the indices (ascending) of the
/// points on the flat part; all of them when the inputs differ in size, there
/// are too few points to split (fewer than 2 × max(minimum, 3)) or the core is
/// degenerate.
std::vector<std::size_t> flat_part_of_face(std::span<const Eigen::Vector3d> points,
                                           std::span<const double> edge_distance_m,
                                           std::span<const double> range_sigma_m, std::size_t minimum);

}  // namespace tachy::core
