// SPDX-License-Identifier: Apache-2.0
// An indexed triangle mesh in double precision: the simulator's world, the CAD
// model and every ray query stand on it. Coordinates may sit far from the
// origin (site coordinates); nothing here assumes they are small.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace tachy::geometry {

using TriangleIndices = std::array<std::uint32_t, 3>;

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  /// Counter-clockwise seen from the front side, so the normal is
  /// (b − a) × (c − a), normalised.
  std::vector<TriangleIndices> triangles;
  /// One per triangle: index into the scene's material table (reflectivity…).
  std::vector<std::uint32_t> material_ids;

  std::size_t triangle_count() const { return triangles.size(); }

  /// Appends another mesh, re-indexing its triangles; materials keep their ids.
  void append(const TriangleMesh& other);

  /// Unit normal of triangle t; zero for a degenerate triangle.
  Eigen::Vector3d normal(std::size_t t) const;

  /// True when every index is in range and there is one material id per triangle.
  bool is_consistent() const;
};

}  // namespace tachy::geometry
