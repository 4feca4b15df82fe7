// SPDX-License-Identifier: Apache-2.0
// Bounding volume hierarchy over a TriangleMesh: nearest hit, occlusion and
// closest point queries in double precision, for the simulated EDM beam and
// camera (thesis ch. 4) and for point-to-plane ICP against the CAD model
// (thesis ch. 6.4).
//
// Shape: a binary tree built by the binned surface-area heuristic, collapsed
// into a 4-wide tree (each node holds the boxes of up to four children). A
// ray then waits for half as many dependent node loads on its way down, which
// is what the traversal's time goes into on large meshes (profiled: the node
// and triangle loads, not the arithmetic).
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
#include "tachy/geometry/triangle_closest_point.hpp"
#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::geometry {

namespace detail {
struct SahNode;  // bvh_sah_build.hpp: the binary tree the 4-wide one is collapsed from
}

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
  std::size_t node_count = 0;  ///< interior nodes, each with 1..Bvh::kWidth children
  std::size_t leaf_count = 0;  ///< leaves: runs of triangles, children of interior nodes
  std::size_t max_leaf_size = 0;
  int max_depth = 0;  ///< nodes on the longest root-to-leaf path, leaf included (root = 1)
};

class Bvh {
 public:
  /// Hard bound on the tree depth: the traversal stacks are fixed arrays of
  /// this size. Deeper subtrees (only for pathological inputs) become leaves.
  static constexpr int kMaxDepth = 64;
  /// Children per interior node.
  static constexpr int kWidth = 4;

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

  std::size_t triangle_count() const { return triangles_.size(); }
  /// Centre of the mesh's bounding box: the frame all stored geometry is relative to.
  const Eigen::Vector3d& local_origin() const { return p_mesh_local_; }
  BvhStats stats() const;

 private:
  /// One interior node: the boxes of up to kWidth children, coordinates laid
  /// out lane by lane so that one traversal step tests all of them with
  /// four-wide arithmetic; two 64-byte cache lines.
  struct alignas(64) Node {
    /// bounds[side][axis][child], side 0 = minimum, 1 = maximum corner; local
    /// frame, padded, then rounded outwards to float: half the memory the
    /// traversal streams through and still conservative. The slab test runs
    /// in float, four children at once, with outward rounding of its own
    /// (double for the rare ray float cannot take; src/bvh_slab.hpp). An
    /// unused slot holds the empty box (+∞, −∞), which no ray overlaps.
    std::array<std::array<std::array<float, kWidth>, 3>, 2> bounds;
    /// Interior child: its index into nodes_; leaf: its first triangle.
    std::array<std::uint32_t, kWidth> offset;
    /// Triangles in a leaf child; 0 for an interior child; kEmptySlot unused.
    std::array<std::uint32_t, kWidth> count;
  };
  static constexpr std::uint32_t kEmptySlot = 0xFFFFFFFFu;

  /// A triangle as the leaf tests read it: vertices in the local frame and
  /// the mesh index beside them, so that a hit needs no second cache miss.
  struct LocalTriangle {
    Eigen::Vector3d a, b, c;
    std::uint32_t id;  ///< index into TriangleMesh::triangles
  };

  /// Picks the box test for the ray (single precision where that is safe,
  /// see bvh_slab.hpp) and runs the traversal with it.
  template <bool kAnyHit>
  std::optional<RayHit> traverse(const Ray& ray) const;
  template <bool kAnyHit, typename SlabRay>
  std::optional<RayHit> traverse_with(const Ray& ray, const Eigen::Vector3d& origin_local,
                                 const SlabRay& slab) const;
  /// Lays the binary SAH tree out as 4-wide nodes; boxes padded by pad_m.
  void collapse(const std::vector<detail::SahNode>& binary, double pad_m);

  Eigen::Vector3d p_mesh_local_ = Eigen::Vector3d::Zero();  ///< local origin in the mesh frame
  /// The root is nodes_[0]; nodes are laid out depth-first. Empty for an empty mesh.
  std::vector<Node> nodes_;
  std::vector<LocalTriangle> triangles_;  ///< in leaf order
};

}  // namespace tachy::geometry
