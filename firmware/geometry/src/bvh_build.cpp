// SPDX-License-Identifier: Apache-2.0
// Bvh construction: validation, the local frame, the binary SAH tree
// (bvh_sah_build.cpp) and its collapse into 4-wide nodes.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "bvh_sah_build.hpp"
#include "bvh_slab.hpp"
#include "tachy/geometry/bvh.hpp"

namespace tachy::geometry {
namespace {

using detail::Box;
using detail::SahNode;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::uint32_t kNoTriangle = std::numeric_limits<std::uint32_t>::max();

// The triangle test decides on vertices rounded to a few ulps of their
// distance D from the ray origin, i.e. as if they moved by ~4εD. Padding every
// box by 2⁻³⁰ of the mesh's half extent keeps the traversal conservative for
// ray origins up to ~10⁶ mesh sizes away, at no measurable cost.
constexpr double kBoxPadRelative = 0x1p-30;

void extend(Box& box, const Eigen::Vector3d& p) {
  for (int i = 0; i < 3; ++i) {
    box[0][i] = std::min(box[0][i], p[i]);
    box[1][i] = std::max(box[1][i], p[i]);
  }
}

Box empty_box() { return {{{kInf, kInf, kInf}, {-kInf, -kInf, -kInf}}}; }

// Half the surface area; 0 for an empty box.
double half_area(const Box& box) {
  if (box[0][0] > box[1][0]) return 0.0;
  const double dx = box[1][0] - box[0][0];
  const double dy = box[1][1] - box[0][1];
  const double dz = box[1][2] - box[0][2];
  return dx * dy + dy * dz + dz * dx;
}

}  // namespace

Bvh::Bvh(const TriangleMesh& mesh, const BvhOptions& options) {
  if (!mesh.is_consistent()) {
    throw std::invalid_argument(
        "Bvh: mesh is inconsistent (a vertex index is out of range or material_ids does not "
        "have one entry per triangle)");
  }
  if (options.bin_count < 2 || options.bin_count > detail::kMaxSahBins) {
    throw std::invalid_argument(fmt::format("Bvh: bin_count must be in [2, {}], got {}",
                                            detail::kMaxSahBins, options.bin_count));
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
                mesh.vertices[tri[2]] - p_mesh_local_, static_cast<std::uint32_t>(t)};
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
  const auto binary = detail::build_sah_tree(
      order, centroids, boxes,
      {options.bin_count, static_cast<std::uint32_t>(options.max_leaf_size), kMaxDepth});
  collapse(binary, kBoxPadRelative * half_extent_m);

  triangles_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const LocalTriangle& source = local[order[i]];
    triangles_[i] = {source.a, source.b, source.c, order[i]};
  }
}

void Bvh::collapse(const std::vector<SahNode>& binary, double pad_m) {
  static_assert(sizeof(Node) == 128, "a 4-wide node is two cache lines");
  nodes_.clear();
  if (binary.empty()) return;

  Node empty{};
  for (auto& axis : empty.bounds[0]) axis.fill(std::numeric_limits<float>::infinity());
  for (auto& axis : empty.bounds[1]) axis.fill(-std::numeric_limits<float>::infinity());
  empty.offset.fill(0);
  empty.count.fill(kEmptySlot);

  // Each wide node stands for the subtree of one binary node (`source`); its
  // children are the frontier reached by opening, largest surface first, the
  // interior binary nodes below it until kWidth children are found. Wide
  // depth is therefore at most binary depth (≤ kMaxDepth).
  struct Task {
    std::uint32_t wide;
    std::uint32_t source;
  };
  nodes_.push_back(empty);
  std::vector<Task> tasks{{0, 0}};
  while (!tasks.empty()) {
    const Task task = tasks.back();
    tasks.pop_back();

    std::array<std::uint32_t, kWidth> children{};
    int child_count = 0;
    const SahNode& source = binary[task.source];
    if (source.count > 0) {
      children[child_count++] = task.source;  // the whole tree is one leaf
    } else {
      children[child_count++] = source.offset;
      children[child_count++] = source.offset + 1;
    }
    while (child_count < kWidth) {
      int widest = -1;
      double widest_area = -1.0;
      for (int c = 0; c < child_count; ++c) {
        const SahNode& child = binary[children[c]];
        if (child.count == 0 && half_area(child.box) > widest_area) {
          widest = c;
          widest_area = half_area(child.box);
        }
      }
      if (widest < 0) break;  // only leaves left
      const std::uint32_t opened = children[widest];
      children[widest] = binary[opened].offset;
      children[child_count++] = binary[opened].offset + 1;
    }

    Node node = empty;
    for (int c = 0; c < child_count; ++c) {
      const SahNode& child = binary[children[c]];
      for (int i = 0; i < 3; ++i) {
        node.bounds[0][i][c] = detail::float_at_or_below(child.box[0][i] - pad_m);
        node.bounds[1][i][c] = detail::float_at_or_above(child.box[1][i] + pad_m);
      }
      node.count[c] = child.count;
      if (child.count > 0) {
        node.offset[c] = child.offset;
      } else {
        // Siblings get consecutive nodes, so a node's children share pages.
        node.offset[c] = static_cast<std::uint32_t>(nodes_.size());
        nodes_.push_back(empty);
      }
    }
    nodes_[task.wide] = node;
    // Pushed last-first so that the first child's subtree is laid out next.
    for (int c = child_count - 1; c >= 0; --c) {
      if (node.count[c] == 0) tasks.push_back({node.offset[c], children[c]});
    }
  }
}

}  // namespace tachy::geometry
