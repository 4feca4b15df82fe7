// SPDX-License-Identifier: Apache-2.0
// Bvh queries: nearest hit, any hit and closest point over the 4-wide tree
// (construction in bvh_build.cpp).
#include "tachy/geometry/bvh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <utility>

#include "bvh_slab.hpp"
#include "tachy/geometry/ray_triangle.hpp"

namespace tachy::geometry {
namespace {

constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

// A child still to visit: the node's offset and count (see Bvh::Node) and the
// key it was ordered by (entry distance, or squared distance to its box).
struct Pending {
  std::uint32_t offset;
  std::uint32_t count;
  double key;
};

// Sorts the first n children nearest first (n ≤ kWidth: insertion sort).
template <std::size_t kLanes>
void sort_nearest_first(std::array<Pending, kLanes>& items, int n) {
  for (int i = 1; i < n; ++i) {
    const Pending item = items[i];
    int j = i;
    for (; j > 0 && items[j - 1].key > item.key; --j) items[j] = items[j - 1];
    items[j] = item;
  }
}

}  // namespace

template <bool kAnyHit>
std::optional<RayHit> Bvh::traverse(const Ray& ray) const {
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3d origin_local = ray.origin - p_mesh_local_;
  if (detail::SlabRayFloat::accepts(origin_local, ray.direction)) {
    return traverse_with<kAnyHit>(ray, origin_local,
                             detail::SlabRayFloat(origin_local, ray.direction, ray.t_min_m));
  }
  return traverse_with<kAnyHit>(ray, origin_local,
                           detail::SlabRayDouble(origin_local, ray.direction, ray.t_min_m));
}

template <bool kAnyHit, typename SlabRay>
std::optional<RayHit> Bvh::traverse_with(const Ray& ray, const Eigen::Vector3d& origin_local,
                                    const SlabRay& slab) const {
  const WatertightRay watertight(origin_local, ray.direction);

  double best_t_m = ray.t_max_m;
  auto box_range_end = SlabRay::range_end(best_t_m);
  std::uint32_t best_id = kNoTriangle;  // mesh index; larger than any real one
  TriangleHit best_hit;

  // At most kWidth − 1 entries per level of the current path.
  std::array<Pending, kWidth * kMaxDepth> stack;
  int top = 0;
  Pending current{0, 0, ray.t_min_m};  // the root
  std::array<double, kWidth> t_entry_m{};
  std::array<Pending, kWidth> entered{};
  for (;;) {
    if (current.count == 0) {
      const Node& node = nodes_[current.offset];
      unsigned hit = slab.hits(node, box_range_end, t_entry_m);
      if (hit != 0) {
        int n = 0;
        for (; hit != 0; hit &= hit - 1) {
          const int c = __builtin_ctz(hit);
          entered[n++] = {node.offset[c], node.count[c], t_entry_m[c]};
        }
        // Nearest child first: its hits shorten best_t_m and cull the others.
        if (n == 2) {
          if (entered[1].key < entered[0].key) std::swap(entered[0], entered[1]);
        } else if (n > 2) {
          sort_nearest_first(entered, n);
        }
        for (int i = n - 1; i > 0; --i) stack[top++] = entered[i];
        current = entered[0];
        continue;
      }
    } else {
      const std::uint32_t end = current.offset + current.count;
      for (std::uint32_t i = current.offset; i < end; ++i) {
        const LocalTriangle& tri = triangles_[i];
        const auto hit = watertight.intersect(tri.a, tri.b, tri.c, ray.t_min_m, best_t_m);
        if (!hit) continue;
        if constexpr (kAnyHit) {
          return RayHit{hit->t_m, hit->barycentric, tri.id, hit->front_facing};
        }
        // hit->t_m ≤ best_t_m here; equal distances go to the lower mesh index.
        if (hit->t_m < best_t_m || tri.id < best_id) {
          best_t_m = hit->t_m;
          box_range_end = SlabRay::range_end(best_t_m);
          best_id = tri.id;
          best_hit = *hit;
        }
      }
    }
    // Pop the next subtree that can still hold a nearer (or equal) hit.
    bool found = false;
    while (top > 0) {
      const Pending& pending = stack[--top];
      if (pending.key <= best_t_m) {
        current = pending;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  if (best_id == kNoTriangle) return std::nullopt;
  return RayHit{best_hit.t_m, best_hit.barycentric, best_id, best_hit.front_facing};
}

std::optional<RayHit> Bvh::intersect(const Ray& ray) const { return traverse<false>(ray); }

bool Bvh::occluded(const Ray& ray) const { return traverse<true>(ray).has_value(); }

std::optional<MeshClosestPoint> Bvh::closest_point(const Eigen::Vector3d& p_mesh,
                                                   double max_distance_m) const {
  if (!p_mesh.allFinite()) throw std::invalid_argument("Bvh::closest_point: query point is not finite");
  if (!(max_distance_m >= 0.0)) {
    throw std::invalid_argument(
        fmt::format("Bvh::closest_point: max_distance_m must be >= 0, got {}", max_distance_m));
  }
  if (nodes_.empty()) return std::nullopt;
  const Eigen::Vector3d p_local = p_mesh - p_mesh_local_;

  double best_d2 = max_distance_m * max_distance_m;
  std::uint32_t best_id = kNoTriangle;  // mesh index; larger than any real one
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero();

  std::array<Pending, kWidth * kMaxDepth> stack;
  int top = 0;
  Pending current{0, 0, 0.0};  // the root
  std::array<Pending, kWidth> near{};
  for (;;) {
    if (current.count == 0) {
      const Node& node = nodes_[current.offset];
      int n = 0;
      for (int c = 0; c < kWidth; ++c) {
        // An unused slot's empty box is infinitely far, which an unbounded
        // query would still accept: skip it by its marker.
        if (node.count[c] == kEmptySlot) continue;
        double d2 = 0.0;
        for (int i = 0; i < 3; ++i) {
          const double below = double{node.bounds[0][i][c]} - p_local[i];
          const double above = p_local[i] - double{node.bounds[1][i][c]};
          const double d = std::max({below, above, 0.0});
          d2 += d * d;
        }
        if (d2 <= best_d2) near[n++] = {node.offset[c], node.count[c], d2};
      }
      if (n > 0) {
        sort_nearest_first(near, n);
        for (int i = n - 1; i > 0; --i) stack[top++] = near[i];
        current = near[0];
        continue;
      }
    } else {
      const std::uint32_t end = current.offset + current.count;
      for (std::uint32_t i = current.offset; i < end; ++i) {
        const LocalTriangle& tri = triangles_[i];
        const Eigen::Vector3d q = closest_point_on_triangle(p_local, tri.a, tri.b, tri.c);
        const double d2 = (q - p_local).squaredNorm();
        if (d2 < best_d2 || (d2 == best_d2 && tri.id < best_id)) {
          best_d2 = d2;
          best_id = tri.id;
          best_point = q;
        }
      }
    }
    bool found = false;
    while (top > 0) {
      const Pending& pending = stack[--top];
      if (pending.key <= best_d2) {
        current = pending;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  if (best_id == kNoTriangle) return std::nullopt;
  return MeshClosestPoint{best_point + p_mesh_local_, best_id, std::sqrt(best_d2)};
}

BvhStats Bvh::stats() const {
  BvhStats stats;
  if (nodes_.empty()) return stats;
  std::vector<std::pair<std::uint32_t, int>> pending{{0, 1}};
  while (!pending.empty()) {
    const auto [index, depth] = pending.back();
    pending.pop_back();
    ++stats.node_count;
    const Node& node = nodes_[index];
    for (int c = 0; c < kWidth; ++c) {
      if (node.count[c] == kEmptySlot) continue;
      if (node.count[c] == 0) {
        pending.push_back({node.offset[c], depth + 1});
        continue;
      }
      ++stats.leaf_count;
      stats.max_leaf_size = std::max<std::size_t>(stats.max_leaf_size, node.count[c]);
      stats.max_depth = std::max(stats.max_depth, depth + 1);
    }
  }
  return stats;
}

}  // namespace tachy::geometry
