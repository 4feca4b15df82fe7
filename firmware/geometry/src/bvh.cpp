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

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "tachy/geometry/ray_triangle.hpp"

namespace tachy::geometry {
namespace {

constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

// Ize 2013: with every slab distance rounded, the far distance enlarged by
// 1 + 2γ₃ (γₙ = nε/(1 − nε), ε = 2⁻⁵³) is never below the exact one.
constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() * 0.5;
constexpr double kGamma3 = 3.0 * kUnitRoundoff / (1.0 - 3.0 * kUnitRoundoff);
constexpr double kRobustFar = 1.0 + 2.0 * kGamma3;

// Two-lane vectors (GCC/Clang vector extension): SSE2 on x86-64, NEON on
// aarch64, pairs of scalar operations elsewhere. Lane-wise IEEE arithmetic,
// exactly as scalar code; a node's kWidth boxes take kWidth / 2 of them.
using Double2 = double __attribute__((vector_size(16)));
using Float2 = float __attribute__((vector_size(8)));

// Two consecutive floats, widened to double.
Double2 widen(const float* lanes) {
#if defined(__SSE2__)
  // One 8-byte load and one conversion; the generic form below costs five
  // instructions on x86-64, where 8-byte vectors have no register class.
  return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(lanes))));
#else
  Float2 narrow;
  std::memcpy(&narrow, lanes, sizeof narrow);
  return __builtin_convertvector(narrow, Double2);
#endif
}

Double2 splat(double x) { return Double2{x, x}; }

// Bit k set when lane k of t0 ≤ lane k of t1 (either way false for NaN,
// though hits() never produces one).
unsigned overlap_bits(Double2 t0, Double2 t1) {
#if defined(__SSE2__)
  // cmplepd + movmskpd; the generic form extracts each lane separately.
  return static_cast<unsigned>(_mm_movemask_pd(_mm_cmple_pd(t0, t1)));
#else
  const auto overlap = t0 <= t1;  // lanes all ones or zero
  return (overlap[0] != 0 ? 1u : 0u) | (overlap[1] != 0 ? 2u : 0u);
#endif
}

// The ray in the local frame as the slab test needs it, each value in both
// lanes. For a zero direction component the inverse is ±∞; a ray lying in a
// slab's boundary plane then yields 0·∞ = NaN, which the comparisons below
// ignore (the ray is inside). |direction| ≤ 1 keeps every inverse non-zero,
// so an unused slot's box (+∞, −∞) gives +∞ entry and −∞ exit: never a hit.
struct SlabRay {
  std::array<Double2, 3> origin;
  std::array<Double2, 3> inv_direction;
  /// inv_direction·(1 + 2γ₃): folding Ize's factor into the inverse keeps the
  /// same number of roundings, so the far distance stays conservative.
  std::array<Double2, 3> inv_direction_far;
  std::array<int, 3> near_side;  ///< 0: the minimum plane is entered first
  double t_min_m;

  SlabRay(const Eigen::Vector3d& origin_local, const Eigen::Vector3d& direction, double t_min)
      : t_min_m(t_min) {
    for (int i = 0; i < 3; ++i) {
      const double inverse = 1.0 / direction[i];
      origin[i] = splat(origin_local[i]);
      inv_direction[i] = splat(inverse);
      inv_direction_far[i] = splat(inverse * kRobustFar);
      near_side[i] = inverse < 0.0 ? 1 : 0;
    }
  }

  /// Which of the node's child boxes the ray overlaps within [t_min_m,
  /// t_max_m] (bit c for child c), and their entry distances.
  template <typename Node, std::size_t kLanes>
  unsigned hits(const Node& node, double t_max_m, std::array<double, kLanes>& t_entry_m) const {
    static_assert(kLanes % 2 == 0, "boxes are tested two at a time");
    unsigned mask = 0;
    for (std::size_t half = 0; half < kLanes / 2; ++half) {
      Double2 t0 = splat(t_min_m);
      Double2 t1 = splat(t_max_m);
      for (int i = 0; i < 3; ++i) {
        const Double2 t_near =
            (widen(&node.bounds[near_side[i]][i][2 * half]) - origin[i]) * inv_direction[i];
        const Double2 t_far =
            (widen(&node.bounds[1 - near_side[i]][i][2 * half]) - origin[i]) * inv_direction_far[i];
        // Written so that a NaN operand leaves t0/t1 unchanged.
        t0 = t_near > t0 ? t_near : t0;
        t1 = t_far < t1 ? t_far : t1;
      }
      std::memcpy(&t_entry_m[2 * half], &t0, sizeof t0);
      mask |= overlap_bits(t0, t1) << (2 * half);
    }
    return mask;
  }
};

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
  const WatertightRay watertight(origin_local, ray.direction);
  const SlabRay slab(origin_local, ray.direction, ray.t_min_m);

  double best_t_m = ray.t_max_m;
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
      unsigned hit = slab.hits(node, best_t_m, t_entry_m);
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
