// SPDX-License-Identifier: Apache-2.0
// The CAD model the registration works against: the triangle mesh, its
// coplanar polygons (geometry/planar_polygons.hpp) and a BVH for the ray and
// closest-point queries of sample picking and ICP. Immutable once built, so
// the daemon and the Monte-Carlo study can share one across procedures.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "tachy/core/registration_types.hpp"
#include "tachy/geometry/bvh.hpp"
#include "tachy/geometry/planar_polygons.hpp"
#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::core {

/// Largest CAD model the registration accepts (triangles): bounds the BVH
/// (≈ 100 B per triangle) and the polygon merge's maps on a controller.
inline constexpr std::size_t kMaxCadTriangles = 2'000'000;

class CadModel {
 public:
  /// Merges polygons and builds the BVH. Errors: invalid_params for an empty
  /// or inconsistent mesh, a non-finite vertex or too many triangles.
  static RegistrationResult<std::shared_ptr<const CadModel>> build(
      geometry::TriangleMesh mesh, std::string source = {},
      const geometry::CoplanarMergeOptions& merge = {});

  const geometry::TriangleMesh& mesh() const { return mesh_; }
  const geometry::PolygonSet& polygons() const { return polygons_; }
  const geometry::Bvh& bvh() const { return *bvh_; }
  const std::string& source() const { return source_; }
  Eigen::Vector3d bounds_min() const { return min_; }
  Eigen::Vector3d bounds_max() const { return max_; }

  /// Polygon hit first by a CAD-frame ray, with the hit distance; kNoPolygon
  /// when nothing (or only a degenerate triangle) is hit.
  std::pair<std::uint32_t, double> first_polygon_hit(const geometry::Ray& ray_cad) const;

  /// {source, triangles, vertices, polygon_count, bounds_min, bounds_max}.
  nlohmann::json summary_json() const;
  /// Polygon i (< polygon count) as cad.info lists it: {id, normal, point,
  /// area_m2, triangles, outline: [[[x, y, z], …], …]}; without the outline,
  /// outline_omitted: true instead. Ids are those register.corner's `faces` take.
  nlohmann::json polygon_json(std::size_t i, bool with_outline = true) const;

 private:
  CadModel() = default;
  geometry::TriangleMesh mesh_;
  geometry::PolygonSet polygons_;
  std::unique_ptr<geometry::Bvh> bvh_;
  std::string source_;
  Eigen::Vector3d min_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d max_ = Eigen::Vector3d::Zero();
};

}  // namespace tachy::core
