// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/triangle_mesh.hpp"

#include <Eigen/Geometry>

namespace tachy::geometry {

void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
  material_ids.insert(material_ids.end(), other.material_ids.begin(), other.material_ids.end());
}

Eigen::Vector3d TriangleMesh::normal(std::size_t t) const {
  const auto& tri = triangles[t];
  const Eigen::Vector3d& a = vertices[tri[0]];
  // Edges relative to one vertex keep precision far from the origin.
  const Eigen::Vector3d n = (vertices[tri[1]] - a).cross(vertices[tri[2]] - a);
  const double length = n.norm();
  return length > 0.0 ? Eigen::Vector3d(n / length) : Eigen::Vector3d::Zero();
}

bool TriangleMesh::is_consistent() const {
  if (material_ids.size() != triangles.size()) return false;
  for (const auto& t : triangles) {
    for (const auto index : t) {
      if (index >= vertices.size()) return false;
    }
  }
  return true;
}

}  // namespace tachy::geometry
