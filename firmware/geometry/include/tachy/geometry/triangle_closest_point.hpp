// SPDX-License-Identifier: Apache-2.0
// Closest point of a triangle to a query point: the leaf test of the BVH's
// closest-point query (point-to-plane ICP against the CAD model, thesis ch. 6.4).
#pragma once

#include <Eigen/Core>

namespace tachy::geometry {

/// Closest point of triangle (a, b, c) to p by Voronoi regions (Ericson,
/// Real-Time Collision Detection, 5.1.5). Degenerate triangles (segments,
/// points) are handled as the nearest of their edges. Any frame; all four
/// points in the same one.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace tachy::geometry
