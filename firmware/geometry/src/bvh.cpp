// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/bvh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <optional>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "tachy/geometry/ray_triangle.hpp"

namespace tachy::geometry {
namespace {

using Box = std::array<std::array<double, 3>, 2>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();
constexpr int kMaxBins = 64;

// Ize 2013: with every slab distance rounded, the far distance enlarged by
// 1 + 2γ₃ (γₙ = nε/(1 − nε), ε = 2⁻⁵³) is never below the exact one.
constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() * 0.5;
constexpr double kGamma3 = 3.0 * kUnitRoundoff / (1.0 - 3.0 * kUnitRoundoff);
constexpr double kRobustFar = 1.0 + 2.0 * kGamma3;

// The triangle test decides on vertices rounded to a few ulps of their
// distance D from the ray origin, i.e. as if they moved by ~4εD. Padding every
// box by 2⁻³⁰ of the mesh's half extent keeps the traversal conservative for
// ray origins up to ~10⁶ mesh sizes away, at no measurable cost.
constexpr double kBoxPadRelative = 0x1p-30;

// SAH cost of one traversal step relative to one triangle test.
constexpr double kTraversalCost = 1.0;

Box empty_box() { return {{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}}}; }

void extend(Box& box, const Box& other) {
  for (int i = 0; i < 3; ++i) {
    box[0][i] = std::min(box[0][i], other[0][i]);
    box[1][i] = std::max(box[1][i], other[1][i]);
  }
}

void extend(Box& box, const Eigen::Vector3d& p) {
  for (int i = 0; i < 3; ++i) {
    box[0][i] = std::min(box[0][i], p[i]);
    box[1][i] = std::max(box[1][i], p[i]);
  }
}

// Half the surface area; 0 for an empty box.
double half_area(const Box& box) {
  if (box[0][0] > box[1][0]) return 0.0;
  const double dx = box[1][0] - box[0][0];
  const double dy = box[1][1] - box[0][1];
  const double dz = box[1][2] - box[0][2];
  return dx * dy + dy * dz + dz * dx;
}

// Nearest float at or below (above) x, so that a float box contains the
// double box it stands for.
float float_at_or_below(double x) {
  if (x < -std::numeric_limits<float>::max()) return -std::numeric_limits<float>::infinity();
  if (x > std::numeric_limits<float>::max()) return std::numeric_limits<float>::max();
  const auto f = static_cast<float>(x);
  return static_cast<double>(f) > x ? std::nextafter(f, -std::numeric_limits<float>::infinity()) : f;
}

float float_at_or_above(double x) { return -float_at_or_below(-x); }

// Two-lane vectors (GCC/Clang vector extension) so that both boxes of a node
// pair are tested at once: SSE2 on x86-64, NEON on aarch64, pairs of scalar
// operations elsewhere. Lane-wise IEEE arithmetic, exactly as scalar code.
using Double2 = double __attribute__((vector_size(16)));
using Float2 = float __attribute__((vector_size(8)));

Double2 widen(const std::array<float, 2>& lanes) {
#if defined(__SSE2__)
  // One 8-byte load and one conversion; the generic form below costs five
  // instructions on x86-64, where 8-byte vectors have no register class.
  return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(lanes.data()))));
#else
  Float2 narrow;
  std::memcpy(&narrow, lanes.data(), sizeof narrow);
  return __builtin_convertvector(narrow, Double2);
#endif
}

// The ray in the local frame as the slab test needs it. For a zero direction
// component the inverse is ±∞; a ray lying in a slab's boundary plane then
// yields 0·∞ = NaN, which the comparisons below ignore (the ray is inside).
struct SlabRay {
  std::array<double, 3> origin;
  std::array<double, 3> inv_direction;
  /// inv_direction·(1 + 2γ₃): folding Ize's factor into the inverse keeps the
  /// same number of roundings, so the far distance stays conservative.
  std::array<double, 3> inv_direction_far;
  std::array<int, 3> near_side;  ///< 0: the minimum plane is entered first
  double t_min_m;

  SlabRay(const Eigen::Vector3d& origin_local, const Eigen::Vector3d& direction, double t_min)
      : t_min_m(t_min) {
    for (int i = 0; i < 3; ++i) {
      origin[i] = origin_local[i];
      inv_direction[i] = 1.0 / direction[i];
      inv_direction_far[i] = inv_direction[i] * kRobustFar;
      near_side[i] = inv_direction[i] < 0.0 ? 1 : 0;
    }
  }

  /// Which of the two boxes of a node pair the ray overlaps within
  /// [t_min_m, t_max_m] (bit c for child c), and their entry distances.
  template <typename Pair>
  unsigned hits(const Pair& pair, double t_max_m, std::array<double, 2>& t_entry_m) const {
    Double2 t0 = {t_min_m, t_min_m};
    Double2 t1 = {t_max_m, t_max_m};
    for (int i = 0; i < 3; ++i) {
      const Double2 t_near = (widen(pair.bounds[near_side[i]][i]) - origin[i]) * inv_direction[i];
      const Double2 t_far = (widen(pair.bounds[1 - near_side[i]][i]) - origin[i]) * inv_direction_far[i];
      // Written so that a NaN operand leaves t0/t1 unchanged.
      t0 = t_near > t0 ? t_near : t0;
      t1 = t_far < t1 ? t_far : t1;
    }
    t_entry_m = {t0[0], t0[1]};
    const auto overlap = t0 <= t1;  // lanes all ones or zero
    return (overlap[0] != 0 ? 1u : 0u) | (overlap[1] != 0 ? 2u : 0u);
  }
};

// Squared distances from p to the two boxes of a node pair (0 inside).
template <typename Pair>
std::array<double, 2> squared_distances(const Pair& pair, const Eigen::Vector3d& p) {
  std::array<double, 2> sum{0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    for (int c = 0; c < 2; ++c) {
      const double below = double{pair.bounds[0][i][c]} - p[i];
      const double above = p[i] - double{pair.bounds[1][i][c]};
      const double d = std::max({below, above, 0.0});
      sum[c] += d * d;
    }
  }
  return sum;
}

Eigen::Vector3d closest_point_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double length2 = ab.squaredNorm();
  if (!(length2 > 0.0)) return a;
  const double s = std::clamp((p - a).dot(ab) / length2, 0.0, 1.0);
  return a + s * ab;
}

}  // namespace

Eigen::Vector3d closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  // Ericson 5.1.5: find the Voronoi region of p (vertex, edge or face) with
  // dot products only, then project onto that feature.
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return a;

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return b;

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return a + (d1 / (d1 - d3)) * ab;

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return c;

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return a + (d2 / (d2 - d6)) * ac;

  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0) {
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  }

  // Face region: va, vb, vc are proportional to the barycentrics; their sum
  // is |ab × ac|². For a sliver triangle the sum is tiny against |ab|²·|ac|²,
  // the barycentrics lose their precision and the projection can land far
  // outside the triangle, so there the nearest of the face projection (when it
  // is inside) and the three edges is taken.
  const double sum = va + vb + vc;
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  std::optional<Eigen::Vector3d> face;
  if (sum > 0.0) {
    const double v = vb / sum;
    const double w = vc / sum;
    if (v >= 0.0 && w >= 0.0 && v + w <= 1.0) face = a + v * ab + w * ac;
  }
  if (face && sum > 1e-6 * scale) return *face;
  const Eigen::Vector3d candidates[4] = {closest_point_on_segment(p, a, b), closest_point_on_segment(p, b, c),
                                         closest_point_on_segment(p, c, a), face.value_or(a)};
  const Eigen::Vector3d* best = &candidates[0];
  for (const auto& q : candidates) {
    if ((q - p).squaredNorm() < (*best - p).squaredNorm()) best = &q;
  }
  return *best;
}

Bvh::Bvh(const TriangleMesh& mesh, const BvhOptions& options) {
  if (!mesh.is_consistent()) {
    throw std::invalid_argument(
        "Bvh: mesh is inconsistent (a vertex index is out of range or material_ids does not "
        "have one entry per triangle)");
  }
  if (options.bin_count < 2 || options.bin_count > kMaxBins) {
    throw std::invalid_argument(
        fmt::format("Bvh: bin_count must be in [2, {}], got {}", kMaxBins, options.bin_count));
  }
  if (options.max_leaf_size < 1 || options.max_leaf_size > 16) {
    throw std::invalid_argument(
        fmt::format("Bvh: max_leaf_size must be in [1, 16], got {}", options.max_leaf_size));
  }
  const std::size_t n = mesh.triangle_count();
  // Leaf offsets and ids are 32-bit; the sentinel kNoTriangle must stay free.
  if (n >= kNoTriangle) {
    throw std::invalid_argument(fmt::format("Bvh: {} triangles exceed the limit of {}", n,
                                            static_cast<std::uint64_t>(kNoTriangle) - 1));
  }
  if (n == 0) return;

  Box world = empty_box();
  for (std::size_t t = 0; t < n; ++t) {
    for (const auto index : mesh.triangles[t]) {
      const Eigen::Vector3d& v = mesh.vertices[index];
      if (!v.allFinite()) {
        throw std::invalid_argument(
            fmt::format("Bvh: vertex {} of triangle {} is not finite", index, t));
      }
      extend(world, v);
    }
  }
  for (int i = 0; i < 3; ++i) p_mesh_local_[i] = 0.5 * (world[0][i] + world[1][i]);

  std::vector<LocalTriangle> local(n);
  std::vector<Box> boxes(n);
  std::vector<Eigen::Vector3d> centroids(n);
  double half_extent_m = 0.0;
  for (std::size_t t = 0; t < n; ++t) {
    const auto& tri = mesh.triangles[t];
    local[t] = {mesh.vertices[tri[0]] - p_mesh_local_, mesh.vertices[tri[1]] - p_mesh_local_,
                mesh.vertices[tri[2]] - p_mesh_local_};
    Box box = empty_box();
    extend(box, local[t].a);
    extend(box, local[t].b);
    extend(box, local[t].c);
    boxes[t] = box;
    for (int i = 0; i < 3; ++i) {
      centroids[t][i] = 0.5 * (box[0][i] + box[1][i]);
      half_extent_m = std::max({half_extent_m, std::abs(box[0][i]), std::abs(box[1][i])});
    }
  }

  std::vector<std::uint32_t> order(n);
  for (std::size_t t = 0; t < n; ++t) order[t] = static_cast<std::uint32_t>(t);
  build(order, centroids, boxes, kBoxPadRelative * half_extent_m, options);

  triangles_.resize(n);
  triangle_ids_ = std::move(order);
  for (std::size_t i = 0; i < n; ++i) triangles_[i] = local[triangle_ids_[i]];
}

void Bvh::build(std::vector<std::uint32_t>& order, const std::vector<Eigen::Vector3d>& centroids,
                const std::vector<Box>& boxes, double pad_m, const BvhOptions& options) {
  struct Task {
    std::uint32_t node;
    std::uint32_t begin;
    std::uint32_t end;
    int depth;
  };
  struct Bin {
    Box box;
    std::uint32_t count;
  };
  const int bin_count = options.bin_count;
  const auto max_leaf = static_cast<std::uint32_t>(options.max_leaf_size);

  // Pair 0 holds the root and an empty box that no query ever overlaps.
  NodePair first{};
  for (int i = 0; i < 3; ++i) {
    first.bounds[0][i][1] = std::numeric_limits<float>::infinity();
    first.bounds[1][i][1] = -std::numeric_limits<float>::infinity();
  }
  node_pairs_.assign(1, first);
  const auto set_leaf = [this](std::uint32_t node, std::uint32_t offset, std::uint32_t count) {
    node_pairs_[node >> 1].offset[node & 1] = offset;
    node_pairs_[node >> 1].count[node & 1] = count;
  };
  std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(order.size()), 1}};
  std::array<std::array<Bin, kMaxBins>, 3> bins{};
  std::array<double, kMaxBins> right_area{};
  std::array<std::uint32_t, kMaxBins> right_count{};

  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();
    const std::uint32_t count = task.end - task.begin;

    Box box = empty_box();
    Box centroid_box = empty_box();
    for (std::uint32_t i = task.begin; i < task.end; ++i) {
      extend(box, boxes[order[i]]);
      extend(centroid_box, centroids[order[i]]);
    }
    NodePair& pair = node_pairs_[task.node >> 1];
    for (int i = 0; i < 3; ++i) {
      pair.bounds[0][i][task.node & 1] = float_at_or_below(box[0][i] - pad_m);
      pair.bounds[1][i][task.node & 1] = float_at_or_above(box[1][i] + pad_m);
    }

    const auto bin_of = [&](std::uint32_t prim, int axis, double scale) {
      const double offset = (centroids[prim][axis] - centroid_box[0][axis]) * scale;
      return std::min(bin_count - 1, static_cast<int>(offset));
    };

    // Binned SAH over all three axes: cost of splitting after bin `best_bin`.
    int best_axis = -1;
    int best_bin = -1;
    double best_cost = kInf;
    if (count > 1) {
      for (int axis = 0; axis < 3; ++axis) {
        const double extent = centroid_box[1][axis] - centroid_box[0][axis];
        if (!(extent > 0.0)) continue;
        const double scale = bin_count / extent;
        auto& axis_bins = bins[axis];
        for (int b = 0; b < bin_count; ++b) axis_bins[b] = {empty_box(), 0};
        for (std::uint32_t i = task.begin; i < task.end; ++i) {
          Bin& bin = axis_bins[bin_of(order[i], axis, scale)];
          extend(bin.box, boxes[order[i]]);
          ++bin.count;
        }
        Box right = empty_box();
        std::uint32_t right_n = 0;
        for (int b = bin_count - 1; b > 0; --b) {
          extend(right, axis_bins[b].box);
          right_n += axis_bins[b].count;
          right_area[b] = half_area(right);
          right_count[b] = right_n;
        }
        Box left = empty_box();
        std::uint32_t left_n = 0;
        for (int b = 0; b < bin_count - 1; ++b) {
          extend(left, axis_bins[b].box);
          left_n += axis_bins[b].count;
          if (left_n == 0 || right_count[b + 1] == 0) continue;
          const double cost = left_n * half_area(left) + right_count[b + 1] * right_area[b + 1];
          if (cost < best_cost) {
            best_cost = cost;
            best_axis = axis;
            best_bin = b;
          }
        }
      }
    }

    const double area = half_area(box);
    const double split_cost =
        best_axis < 0 ? kInf : kTraversalCost + (area > 0.0 ? best_cost / area : 0.0);
    const bool must_stop = count <= 1 || task.depth >= kMaxDepth;
    const bool may_stop = count <= max_leaf && static_cast<double>(count) <= split_cost;
    if (must_stop || may_stop) {
      set_leaf(task.node, task.begin, count);
      continue;
    }

    std::uint32_t mid = 0;
    if (best_axis >= 0) {
      const double scale =
          bin_count / (centroid_box[1][best_axis] - centroid_box[0][best_axis]);
      const auto split = std::partition(
          order.begin() + task.begin, order.begin() + task.end,
          [&](std::uint32_t prim) { return bin_of(prim, best_axis, scale) <= best_bin; });
      mid = static_cast<std::uint32_t>(split - order.begin());
    }
    if (mid <= task.begin || mid >= task.end) {
      // All centroids coincide (or the split degenerated): any halving is as
      // good as another and keeps leaves within max_leaf_size.
      mid = task.begin + count / 2;
    }

    const auto first_child = static_cast<std::uint32_t>(2 * node_pairs_.size());
    node_pairs_.push_back({});
    set_leaf(task.node, first_child, 0);  // count 0: interior
    // Right pushed first so that the left subtree is built (and laid out) next.
    tasks.push_back({first_child + 1, mid, task.end, task.depth + 1});
    tasks.push_back({first_child, task.begin, mid, task.depth + 1});
  }
}

template <bool kAnyHit>
std::optional<RayHit> Bvh::traverse(const Ray& ray) const {
  if (node_pairs_.empty()) return std::nullopt;
  const Eigen::Vector3d origin_local = ray.origin - p_mesh_local_;
  const WatertightRay watertight(origin_local, ray.direction);
  const SlabRay slab(origin_local, ray.direction, ray.t_min_m);

  double best_t_m = ray.t_max_m;
  std::uint32_t best_index = kNoTriangle;  // into triangles_
  TriangleHit best_hit;

  std::array<double, 2> t_entry_m{};
  if ((slab.hits(node_pairs_[0], best_t_m, t_entry_m) & 1u) == 0) return std::nullopt;

  struct Pending {
    std::uint32_t node;
    double t_entry_m;
  };
  std::array<Pending, kMaxDepth> stack;
  int top = 0;
  std::uint32_t current = 0;
  for (;;) {
    const NodePair& holder = node_pairs_[current >> 1];
    const std::uint32_t offset = holder.offset[current & 1];
    const std::uint32_t count = holder.count[current & 1];
    if (count == 0) {
      const unsigned hit = slab.hits(node_pairs_[offset >> 1], best_t_m, t_entry_m);
      if (hit != 0) {
        // Nearer child first: its hits shorten best_t_m and cull the other.
        // Branch-free past this point: the choice is data-dependent and
        // mispredicts too often to be a jump.
        const bool left_first = hit == 1u || (hit == 3u && t_entry_m[0] <= t_entry_m[1]);
        stack[top] = {left_first ? offset + 1 : offset, t_entry_m[left_first ? 1 : 0]};
        top += hit == 3u ? 1 : 0;
        current = left_first ? offset : offset + 1;
        continue;
      }
    } else {
      const std::uint32_t end = offset + count;
      for (std::uint32_t i = offset; i < end; ++i) {
        const LocalTriangle& tri = triangles_[i];
        const auto hit = watertight.intersect(tri.a, tri.b, tri.c, ray.t_min_m, best_t_m);
        if (!hit) continue;
        if constexpr (kAnyHit) {
          return RayHit{hit->t_m, hit->barycentric, triangle_ids_[i], hit->front_facing};
        }
        // hit->t_m ≤ best_t_m here; equal distances go to the lower mesh index.
        if (hit->t_m < best_t_m || best_index == kNoTriangle ||
            triangle_ids_[i] < triangle_ids_[best_index]) {
          best_t_m = hit->t_m;
          best_index = i;
          best_hit = *hit;
        }
      }
    }
    // Pop the next subtree that can still hold a nearer (or equal) hit.
    bool found = false;
    while (top > 0) {
      const Pending& pending = stack[--top];
      if (pending.t_entry_m <= best_t_m) {
        current = pending.node;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  if (best_index == kNoTriangle) return std::nullopt;
  return RayHit{best_hit.t_m, best_hit.barycentric, triangle_ids_[best_index],
                best_hit.front_facing};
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
  if (node_pairs_.empty()) return std::nullopt;
  const Eigen::Vector3d p_local = p_mesh - p_mesh_local_;

  double best_d2 = max_distance_m * max_distance_m;
  std::uint32_t best_index = kNoTriangle;
  Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
  if (squared_distances(node_pairs_[0], p_local)[0] > best_d2) return std::nullopt;

  struct Pending {
    std::uint32_t node;
    double d2;
  };
  std::array<Pending, kMaxDepth> stack;
  int top = 0;
  std::uint32_t current = 0;
  for (;;) {
    const NodePair& holder = node_pairs_[current >> 1];
    const std::uint32_t offset = holder.offset[current & 1];
    const std::uint32_t count = holder.count[current & 1];
    if (count == 0) {
      const auto d2 = squared_distances(node_pairs_[offset >> 1], p_local);
      const bool near_left = d2[0] <= best_d2;
      const bool near_right = d2[1] <= best_d2;
      if (near_left && near_right) {
        if (d2[0] <= d2[1]) {
          stack[top++] = {offset + 1, d2[1]};
          current = offset;
        } else {
          stack[top++] = {offset, d2[0]};
          current = offset + 1;
        }
        continue;
      }
      if (near_left || near_right) {
        current = near_left ? offset : offset + 1;
        continue;
      }
    } else {
      const std::uint32_t end = offset + count;
      for (std::uint32_t i = offset; i < end; ++i) {
        const LocalTriangle& tri = triangles_[i];
        const Eigen::Vector3d q = closest_point_on_triangle(p_local, tri.a, tri.b, tri.c);
        const double d2 = (q - p_local).squaredNorm();
        if (d2 < best_d2 || (d2 == best_d2 && (best_index == kNoTriangle ||
                                               triangle_ids_[i] < triangle_ids_[best_index]))) {
          best_d2 = d2;
          best_index = i;
          best_point = q;
        }
      }
    }
    bool found = false;
    while (top > 0) {
      const Pending& pending = stack[--top];
      if (pending.d2 <= best_d2) {
        current = pending.node;
        found = true;
        break;
      }
    }
    if (!found) break;
  }
  if (best_index == kNoTriangle) return std::nullopt;
  return MeshClosestPoint{best_point + p_mesh_local_, triangle_ids_[best_index],
                          std::sqrt(best_d2)};
}

BvhStats Bvh::stats() const {
  BvhStats stats;
  if (node_pairs_.empty()) return stats;
  std::vector<std::pair<std::uint32_t, int>> pending{{0, 1}};
  while (!pending.empty()) {
    const auto [index, depth] = pending.back();
    pending.pop_back();
    ++stats.node_count;
    stats.max_depth = std::max(stats.max_depth, depth);
    const std::uint32_t offset = node_pairs_[index >> 1].offset[index & 1];
    const std::uint32_t count = node_pairs_[index >> 1].count[index & 1];
    if (count > 0) {
      ++stats.leaf_count;
      stats.max_leaf_size = std::max<std::size_t>(stats.max_leaf_size, count);
    } else {
      pending.push_back({offset, depth + 1});
      pending.push_back({offset + 1, depth + 1});
    }
  }
  return stats;
}

}  // namespace tachy::geometry
