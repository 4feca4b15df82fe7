// SPDX-License-Identifier: Apache-2.0
#include "bvh_sah_build.hpp"

#include <algorithm>
#include <limits>

namespace tachy::geometry::detail {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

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

}  // namespace

std::vector<SahNode> build_sah_tree(std::vector<std::uint32_t>& order,
                                    const std::vector<Eigen::Vector3d>& centroids,
                                    const std::vector<Box>& boxes, const SahParameters& parameters) {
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
  std::vector<SahNode> nodes;
  if (order.empty()) return nodes;
  const int bin_count = parameters.bin_count;
  const std::uint32_t max_leaf = parameters.max_leaf_size;

  nodes.push_back({empty_box(), 0, 0});
  std::vector<Task> tasks{{0, 0, static_cast<std::uint32_t>(order.size()), 1}};
  std::array<std::array<Bin, kMaxSahBins>, 3> bins{};
  std::array<double, kMaxSahBins> right_area{};
  std::array<std::uint32_t, kMaxSahBins> right_count{};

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
    nodes[task.node].box = box;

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
    const bool must_stop = count <= 1 || task.depth >= parameters.max_depth;
    const bool may_stop = count <= max_leaf && static_cast<double>(count) <= split_cost;
    if (must_stop || may_stop) {
      nodes[task.node].offset = task.begin;
      nodes[task.node].count = count;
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

    const auto first_child = static_cast<std::uint32_t>(nodes.size());
    nodes.push_back({empty_box(), 0, 0});
    nodes.push_back({empty_box(), 0, 0});
    nodes[task.node].offset = first_child;
    nodes[task.node].count = 0;  // interior
    // Right pushed first so that the left subtree is built next.
    tasks.push_back({first_child + 1, mid, task.end, task.depth + 1});
    tasks.push_back({first_child, task.begin, mid, task.depth + 1});
  }
  return nodes;
}

}  // namespace tachy::geometry::detail
