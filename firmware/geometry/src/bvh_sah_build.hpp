// SPDX-License-Identifier: Apache-2.0
// Internal to the geometry library: the binned-SAH binary tree that Bvh
// collapses into its 4-wide traversal layout.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

namespace tachy::geometry::detail {

/// Axis-aligned box: box[0] minimum corner, box[1] maximum corner.
using Box = std::array<std::array<double, 3>, 2>;

/// One node of the binary tree.
struct SahNode {
  Box box;                 ///< bounds of the node's triangles (not padded)
  std::uint32_t offset;    ///< interior: index of the first child (the second is offset + 1);
                           ///< leaf: first position in the triangle order
  std::uint32_t count;     ///< triangles in a leaf; 0 for an interior node
};

/// Parameters of the build, already validated by Bvh.
struct SahParameters {
  int bin_count;                ///< SAH bins per axis, 2..kMaxSahBins
  std::uint32_t max_leaf_size;  ///< a leaf holds at most this many triangles (see below)
  int max_depth;                ///< nodes deeper than this become leaves (root = 1)
};

inline constexpr int kMaxSahBins = 64;

/// Binned surface-area heuristic on triangle centroids (one primitive per
/// triangle). Reorders `order` (triangle indices) so that every leaf covers a
/// contiguous run of it; node 0 is the root, children are laid out depth-first.
/// A leaf exceeds max_leaf_size only at the depth limit. order, centroids and
/// boxes index the same triangles; empty input gives an empty tree.
std::vector<SahNode> build_sah_tree(std::vector<std::uint32_t>& order,
                                    const std::vector<Eigen::Vector3d>& centroids,
                                    const std::vector<Box>& boxes, const SahParameters& parameters);

}  // namespace tachy::geometry::detail
