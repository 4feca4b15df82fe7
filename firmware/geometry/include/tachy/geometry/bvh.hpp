// SPDX-License-Identifier: Apache-2.0
// Bounding volume hierarchy over a TriangleMesh: nearest hit, occlusion and
// closest point queries in double precision, for the simulated EDM beam and
// camera (thesis ch. 4) and for point-to-plane ICP against the CAD model
// (thesis ch. 6.4).
//
// Precision: site meshes sit far from the origin (1e5 m and more). The BVH
// stores every vertex relative to a local origin, the centre of the mesh's
// bounding box, and moves each query into that frame once; all arithmetic
// then runs on small numbers. A mesh and a ray translated together by a
// large offset give the same hit/miss decisions and distances to ~1e-9 m.
//
// Watertightness: leaves use the watertight ray–triangle test (ray_triangle.hpp);
// the traversal is conservative (Ize 2013, "Robust BVH Ray Traversal": the far
// slab distance is enlarged by 1 + 2γ₃, and boxes are padded by a tiny fraction
// of the mesh size to cover the triangle test's own rounding), so a box is never
// skipped while one of its triangles could still report a hit.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <vector>

#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::geometry {

/// Nearest intersection of a ray with a mesh.
struct RayHit {
  double t_m = 0.0;  ///< distance along the ray, metres
  /// Weights of the triangle's vertices (in TriangleIndices order).
  Eigen::Vector3d barycentric = Eigen::Vector3d::Zero();
  std::uint32_t triangle = 0;  ///< index into TriangleMesh::triangles
  bool front_facing = false;   ///< the ray arrives against the triangle's normal
};

/// Point of a mesh nearest to a query point.
struct MeshClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< p_mesh, metres
  std::uint32_t triangle = 0;                       ///< index into TriangleMesh::triangles
  double distance_m = 0.0;                          ///< |point − query|
};

/// Build parameters. Binned surface-area heuristic (SAH) on triangle centroids.
struct BvhOptions {
  int bin_count = 12;     ///< SAH bins per axis, 2..64
  int max_leaf_size = 4;  ///< a leaf holds at most this many triangles, 1..16
                          ///< (except coincident centroids at the depth limit)
};

/// Shape of a built hierarchy, for tests and benchmarks.
struct BvhStats {
  std::size_t node_count = 0;
  std::size_t leaf_count = 0;
  std::size_t max_leaf_size = 0;
  int max_depth = 0;  ///< root = 1
};

/// Closest point of triangle (a, b, c) to p by Voronoi regions (Ericson,
/// Real-Time Collision Detection, 5.1.5). Degenerate triangles (segments,
/// points) are handled as the nearest of their edges.
Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c);

class Bvh {
 public:
  /// Hard bound on the tree depth: the traversal stacks are fixed arrays of
  /// this size. Deeper subtrees (only for pathological inputs) become leaves.
  static constexpr int kMaxDepth = 64;

  /// Builds over all triangles of the mesh. The BVH keeps its own copy of the
  /// geometry; the mesh may change or go away afterwards. Throws
  /// std::invalid_argument for an inconsistent mesh (TriangleMesh::is_consistent),
  /// a non-finite vertex used by a triangle, or options out of range. Degenerate
  /// triangles are kept: rays never hit them, closest points may lie on them.
  explicit Bvh(const TriangleMesh& mesh, const BvhOptions& options = {});

  /// Nearest hit with t ∈ [ray.t_min_m, ray.t_max_m] (either side facing), in
  /// the mesh's frame. Equal distances resolve to the lower triangle index, so
  /// the result does not depend on the tree. Ray invariants: see Ray.
  std::optional<RayHit> intersect(const Ray& ray) const;

  /// True when any triangle is hit with t ∈ [ray.t_min_m, ray.t_max_m]; stops
  /// at the first one found (shadow and line-of-sight rays).
  bool occluded(const Ray& ray) const;

  /// Point of the mesh nearest to p_mesh, if one lies within max_distance_m
  /// (inclusive). Equal distances resolve to the lower triangle index. Throws
  /// std::invalid_argument when p_mesh is not finite or max_distance_m is
  /// negative or NaN.
  std::optional<MeshClosestPoint> closest_point(
      const Eigen::Vector3d& p_mesh,
      double max_distance_m = std::numeric_limits<double>::infinity()) const;

  std::size_t triangle_count() const { return triangle_ids_.size(); }
  /// Centre of the mesh's bounding box: the frame all stored geometry is relative to.
  const Eigen::Vector3d& local_origin() const { return p_mesh_local_; }
  BvhStats stats() const;

 private:
  /// Two sibling nodes in one 64-byte cache line, coordinates interleaved so
  /// that one traversal step tests both boxes with two-wide arithmetic.
  struct alignas(64) NodePair {
    /// bounds[side][axis][child], side 0 = minimum, 1 = maximum corner; local
    /// frame, padded, then rounded outwards to float: half the memory the
    /// traversal streams through and still conservative. The slab test itself
    /// runs in double.
    std::array<std::array<std::array<float, 2>, 3>, 2> bounds;
    /// Interior: first child (the second is offset + 1); leaf: first triangle.
    std::array<std::uint32_t, 2> offset;
    std::array<std::uint32_t, 2> count;  ///< triangles in the leaf; 0 for an interior node
  };
  struct LocalTriangle {
    Eigen::Vector3d a, b, c;  ///< local frame
  };

  template <bool kAnyHit>
  std::optional<RayHit> traverse(const Ray& ray) const;
  void build(std::vector<std::uint32_t>& order, const std::vector<Eigen::Vector3d>& centroids,
             const std::vector<std::array<std::array<double, 3>, 2>>& boxes, double pad_m,
             const BvhOptions& options);

  Eigen::Vector3d p_mesh_local_ = Eigen::Vector3d::Zero();  ///< local origin in the mesh frame
  /// Node i is entry i % 2 of node_pairs_[i / 2]. The root is node 0 (node 1
  /// is unused), siblings are 2k and 2k + 1, laid out depth-first.
  std::vector<NodePair> node_pairs_;
  std::vector<LocalTriangle> triangles_;       ///< in leaf order
  std::vector<std::uint32_t> triangle_ids_;    ///< mesh index of triangles_[i]
};

}  // namespace tachy::geometry
