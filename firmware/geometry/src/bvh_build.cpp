// SPDX-License-Identifier: Apache-2.0
// Bvh construction: validation, the local frame, the binary SAH tree
// (bvh_sah_build.cpp) and its collapse into 4-wide nodes.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "bvh_sah_build.hpp"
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

// A mesh larger than this cannot have its boxes quantised (the grid steps
// and origins must stay within float range).
constexpr double kMaxHalfExtent_m = 1e30;

// Grid steps 2^e are kept in [2^kMinExponent, 2^kMaxExponent]: normal doubles
// and floats, and small enough integers for Node::exponent.
constexpr int kMinExponent = -120;
constexpr int kMaxExponent = 119;

// Splits every leaf longer than max_count into a subtree of leaves with the
// same box (the SAH build exceeds the leaf size only at its depth limit).
void split_long_leaves(std::vector<SahNode>& binary, std::uint32_t max_count) {
  for (std::size_t i = 0; i < binary.size(); ++i) {
    const SahNode leaf = binary[i];
    if (leaf.count <= max_count) continue;
    const std::uint32_t half = leaf.count / 2;
    binary[i] = {leaf.box, static_cast<std::uint32_t>(binary.size()), 0};
    binary.push_back({leaf.box, leaf.offset, half});
    binary.push_back({leaf.box, leaf.offset + half, leaf.count - half});
  }
}

// Quantised bounds of one axis for the given grid, rounded outwards and
// checked exactly; nothing when a bound does not fit the 8-bit range.
struct AxisGrid {
  double origin;
  double step;
};

std::optional<std::uint8_t> quantise_below(double x, const AxisGrid& grid) {
  double q = std::clamp(std::floor((x - grid.origin) / grid.step), 0.0, 255.0);
  while (q > 0.0 && grid.origin + q * grid.step > x) q -= 1.0;
  if (!(grid.origin + q * grid.step <= x)) return std::nullopt;
  return static_cast<std::uint8_t>(q);
}

std::optional<std::uint8_t> quantise_above(double x, const AxisGrid& grid) {
  double q = std::clamp(std::ceil((x - grid.origin) / grid.step), 0.0, 255.0);
  while (q < 255.0 && grid.origin + q * grid.step < x) q += 1.0;
  if (!(grid.origin + q * grid.step >= x)) return std::nullopt;
  return static_cast<std::uint8_t>(q);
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

  if (!(half_extent_m <= kMaxHalfExtent_m)) {
    throw std::invalid_argument(
        fmt::format("Bvh: the mesh extends {} m from its centre, more than the limit of {} m",
                    half_extent_m, kMaxHalfExtent_m));
  }

  std::vector<std::uint32_t> order(n);
  for (std::size_t t = 0; t < n; ++t) order[t] = static_cast<std::uint32_t>(t);
  auto binary = detail::build_sah_tree(
      order, centroids, boxes,
      {options.bin_count, static_cast<std::uint32_t>(options.max_leaf_size), kMaxDepth});
  collapse(std::move(binary), kBoxPadRelative * half_extent_m);

  triangles_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const LocalTriangle& source = local[order[i]];
    triangles_[i] = {source.a, source.b, source.c, order[i]};
  }
}

void Bvh::collapse(std::vector<SahNode> binary, double pad_m) {
  static_assert(sizeof(Node) == 64, "a 4-wide node is one cache line");
  nodes_.clear();
  if (binary.empty()) return;
  split_long_leaves(binary, kMaxSlotTriangles);

  Node empty{};
  empty.origin.fill(0.0f);
  empty.exponent.fill(0);
  empty.used = 0;
  for (auto& axis : empty.quantised[0]) axis.fill(255);
  for (auto& axis : empty.quantised[1]) axis.fill(0);
  empty.offset.fill(0);
  empty.count.fill(kEmptySlot);

  // Each wide node stands for the subtree of one binary node (`source`); its
  // children are the frontier reached by opening, largest surface first, the
  // interior binary nodes below it until kWidth children are found. Wide
  // depth is therefore at most binary depth.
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
    std::array<Box, kWidth> padded{};
    for (int c = 0; c < child_count; ++c) {
      const SahNode& child = binary[children[c]];
      for (int i = 0; i < 3; ++i) {
        padded[c][0][i] = child.box[0][i] - pad_m;
        padded[c][1][i] = child.box[1][i] + pad_m;
      }
      node.used |= static_cast<std::uint8_t>(1u << c);
      node.count[c] = static_cast<std::uint16_t>(child.count);
      if (child.count > 0) {
        node.offset[c] = child.offset;
      } else {
        // Siblings get consecutive nodes, so a node's children share pages.
        node.offset[c] = static_cast<std::uint32_t>(nodes_.size());
        nodes_.push_back(empty);
      }
    }
    quantise(node, padded, child_count);
    nodes_[task.wide] = node;
    // Pushed last-first so that the first child's subtree is laid out next.
    for (int c = child_count - 1; c >= 0; --c) {
      if (node.count[c] == 0) tasks.push_back({node.offset[c], children[c]});
    }
  }
}

void Bvh::quantise(Node& node, const std::array<Box, kWidth>& boxes, int child_count) {
  for (int i = 0; i < 3; ++i) {
    double lo = kInf;
    double hi = -kInf;
    for (int c = 0; c < child_count; ++c) {
      lo = std::min(lo, boxes[c][0][i]);
      hi = std::max(hi, boxes[c][1][i]);
    }
    // The finest step that spans the node in 253 steps (two spare for the
    // origin's rounding down and the outward rounding), but no finer than
    // 2⁻²² of the node's magnitude, so that the origin, a multiple of the
    // step, has at most 24 significant bits and is exact as a float.
    int exponent = kMinExponent;
    const double extent = hi - lo;
    if (extent > 0.0) exponent = std::max(exponent, std::ilogb(extent / 253.0) + 1);
    const double magnitude = std::max(std::abs(lo), std::abs(hi));
    if (magnitude > 0.0) exponent = std::max(exponent, std::ilogb(magnitude) - 22);
    for (;; ++exponent) {
      if (exponent > kMaxExponent) {
        throw std::logic_error("Bvh: a node's boxes cannot be quantised");  // excluded by kMaxHalfExtent_m
      }
      const double step = std::ldexp(1.0, exponent);
      const AxisGrid grid{std::floor(lo / step) * step, step};
      if (static_cast<double>(static_cast<float>(grid.origin)) != grid.origin) continue;
      bool fits = true;
      for (int c = 0; c < child_count && fits; ++c) {
        const auto below = quantise_below(boxes[c][0][i], grid);
        const auto above = quantise_above(boxes[c][1][i], grid);
        fits = below.has_value() && above.has_value();
        if (fits) {
          node.quantised[0][i][c] = *below;
          node.quantised[1][i][c] = *above;
        }
      }
      if (!fits) continue;
      node.origin[i] = static_cast<float>(grid.origin);
      node.exponent[i] = static_cast<std::int8_t>(exponent);
      break;
    }
  }
}

}  // namespace tachy::geometry
