// SPDX-License-Identifier: Apache-2.0
// Connected coplanar faces of a triangle mesh merged into planar polygons: a
// plane with an outline (outer boundary and holes). The registration works on
// these rather than on triangles (thesis §6.1.5: "connected, co-planar
// polygons are joined together for further sampling"; the CAD corner of
// fig. 6.4 is three of them).
//
// Merging is region growing from a seed triangle: a neighbour across a shared
// edge joins when its normal is within angle_tolerance_rad of the seed's and
// its vertices lie within distance_tolerance_m of the seed's plane. Measuring
// against the seed (not the last triangle added) keeps a tessellated curved
// surface from drifting into one "plane". Vertices are welded by position
// first (weld_tolerance_m), so STL files without shared indices merge too.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <limits>
#include <vector>

#include "tachy/geometry/plane_fit.hpp"
#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::geometry {

struct CoplanarMergeOptions {
  double angle_tolerance_rad = 1e-3;    ///< > 0
  double distance_tolerance_m = 1e-3;   ///< > 0
  double weld_tolerance_m = 1e-6;       ///< > 0; vertices closer than this are one vertex
};

struct PlanarPolygon {
  /// Normal = the area-weighted normal of its triangles (their front side,
  /// counter-clockwise winding); point = the area-weighted centroid.
  Plane plane;
  /// In-plane orthonormal axes: (u, v, plane.normal) is right-handed.
  Eigen::Vector3d u_axis = Eigen::Vector3d::UnitX();
  Eigen::Vector3d v_axis = Eigen::Vector3d::UnitY();
  std::vector<std::uint32_t> triangles;  ///< indices into the mesh, ascending
  /// The triangles' corners projected into the plane, (u, v) about plane.point.
  std::vector<std::array<Eigen::Vector2d, 3>> triangles_2d;
  /// Boundary edges (used by one triangle of the polygon), in the mesh frame.
  std::vector<std::array<Eigen::Vector3d, 2>> boundary_edges;
  /// The boundary chained into closed loops (outer outline and holes; each
  /// loop lists its vertices once, the closing edge is implied).
  std::vector<std::vector<Eigen::Vector3d>> outline_loops;
  double area_m2 = 0.0;
  Eigen::Vector2d min_2d = Eigen::Vector2d::Zero();  ///< bounding rectangle in (u, v)
  Eigen::Vector2d max_2d = Eigen::Vector2d::Zero();

  /// (u, v) coordinates of p's projection onto the plane.
  Eigen::Vector2d to_2d(const Eigen::Vector3d& p) const;
  /// The point of the plane at (u, v).
  Eigen::Vector3d from_2d(const Eigen::Vector2d& uv) const;
  /// True when p's projection lies in one of the polygon's triangles
  /// (boundary included, with a relative tolerance of 1e-9 of the extent).
  bool contains_projection(const Eigen::Vector3d& p) const;
  /// Distance of p's projection to the nearest boundary edge, metres.
  double distance_to_outline_m(const Eigen::Vector3d& p) const;
  /// Distance of p to the polygon as a surface patch, metres.
  double distance_m(const Eigen::Vector3d& p) const;
};

inline constexpr std::uint32_t kNoPolygon = std::numeric_limits<std::uint32_t>::max();

struct PolygonSet {
  std::vector<PlanarPolygon> polygons;  ///< ordered by their lowest triangle index
  /// Polygon of each mesh triangle; kNoPolygon for degenerate (zero-area) ones.
  std::vector<std::uint32_t> polygon_of_triangle;
};

/// Merges a mesh's triangles into polygons. Throws std::invalid_argument for
/// an inconsistent mesh, a non-finite vertex or options out of range.
PolygonSet merge_coplanar_faces(const TriangleMesh& mesh, const CoplanarMergeOptions& options = {});

}  // namespace tachy::geometry
