// SPDX-License-Identifier: Apache-2.0
// Measurement order for a set of target directions (thesis 6.1.6, eqns.
// 6.8–6.10): visit every target once, starting from the current pointing,
// with the least total cost. The thesis states the problem as a travelling
// salesman ILP; the instrument never has to return to where it started, so
// tachy solves the *open-path* variant with a fixed first node.
//
// Node numbering on every interface below: node 0 is the start (the current
// pointing), node k ≥ 1 is target k − 1. An order is a permutation of target
// indices 0 … n−1 (not node numbers), in measurement sequence.
//
// Algorithms:
//   * n ≤ TspOptions::exact_max_targets (default 13): Held–Karp dynamic
//     programming, O(2ⁿ·n²) time, O(2ⁿ·n) memory — the exact optimum.
//   * larger n: nearest-neighbour construction and the given order as two
//     deterministic starts, each improved on candidate-neighbour lists by
//     2-opt, Or-opt (segments of 1–3 targets moved in both orientations) and
//     or-3opt (two adjacent segments trade places) until no move improves;
//     then iterated local search from the better one: seeded random kicks
//     (two segments exchanged across a third), each kept only if the local
//     search after it ends strictly cheaper, until the kicks are used up or
//     TspOptions::patience of them in a row kept nothing. O(n²) cost
//     evaluations to set up, O(n·K) memory beyond the input (K =
//     TspOptions::neighbours) plus, for a matrix, a padded copy of it.
//     Measured (x86-64, one core): ≈ 1.5 ms for 30 room samples, ≈ 2.3 ms
//     for n = 40, ≈ 8 ms for n = 200, ≈ 6 s for n = kTspMaxTargets through
//     the callable overload.
// Both are deterministic: the same input and options give the same order.
// Neither ever returns an order worse than the given one: the result is
// compared with the input order 0, 1, …, n−1 and the input order is returned
// unless the search found something strictly cheaper.
//
// Costs need not be symmetric: every move is evaluated with the directed
// costs it actually changes (a reversed segment's internal edges included).
// Moves back into the start (column 0) and the diagonal are never used, so
// they are neither read nor checked; every other cost must be finite and ≥ 0.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include "tachy/core/pointing_cost.hpp"
#include "tachy/hal/axis_motion.hpp"

namespace tachy::core {

/// Largest number of targets solve_tsp accepts. Setup is O(n²) cost
/// evaluations (≈ 10⁸ at the bound); a dense matrix at the bound would take
/// 800 MB, so above kTspDenseMaxTargets the callable overload evaluates costs
/// on demand instead of caching them.
inline constexpr std::size_t kTspMaxTargets = 10000;

/// Largest n the Held–Karp solver accepts: 2¹⁶·16 states, 8.4 MB of doubles.
inline constexpr std::size_t kTspExactLimit = 16;

/// Default n up to which solve_tsp is exact (≈ 1 MB, a few ms).
inline constexpr std::size_t kTspExactMaxTargets = 13;

/// Up to this many targets the callable overload caches all costs in a
/// matrix first ((n+1)² doubles, 8.4 MB at the bound).
inline constexpr std::size_t kTspDenseMaxTargets = 1024;

/// Square matrix of move costs, row-major, cost(from_node, to_node), in any
/// one unit (seconds for slew time, radians for great-circle distance).
class TspCostMatrix {
 public:
  /// An all-zero matrix for node_count nodes (start + targets).
  explicit TspCostMatrix(std::size_t node_count);
  /// Takes node_count² values, row-major; throws std::invalid_argument when
  /// the size does not match. Values are checked by solve_tsp, not here.
  TspCostMatrix(std::size_t node_count, std::vector<double> row_major);

  std::size_t node_count() const noexcept { return node_count_; }
  /// node_count − 1, or 0 for an empty matrix.
  std::size_t target_count() const noexcept { return node_count_ == 0 ? 0 : node_count_ - 1; }

  /// Unchecked access; from_node, to_node < node_count().
  double operator()(std::size_t from_node, std::size_t to_node) const noexcept {
    return values_[from_node * node_count_ + to_node];
  }
  double& operator()(std::size_t from_node, std::size_t to_node) noexcept {
    return values_[from_node * node_count_ + to_node];
  }

 private:
  std::size_t node_count_;
  std::vector<double> values_;
};

/// What the pointing cost between two directions measures.
enum class PointingMetric {
  kSlewTime,     ///< seconds, slew_cost_s from the servo model (the default)
  kGreatCircle,  ///< radians, central angle between the lines of sight (eqn. 6.9)
};

/// The (n+1)×(n+1) matrix for measuring `targets` starting from `start`
/// (node 0). `servo` is only read for PointingMetric::kSlewTime. Throws
/// std::invalid_argument for more than kTspMaxTargets targets.
TspCostMatrix pointing_cost_matrix(const Direction& start, std::span<const Direction> targets,
                                   const hal::ServoModel& servo,
                                   PointingMetric metric = PointingMetric::kSlewTime);

/// Cost of moving from node `from_node` to node `to_node` (numbering as
/// above). Must be deterministic: the solver calls it many times per pair.
using TspCostFunction = std::function<double(std::size_t from_node, std::size_t to_node)>;

struct TspOptions {
  /// Solve exactly (Held–Karp) up to this many targets; ≤ kTspExactLimit.
  /// 0 forces the heuristic for every n ≥ 2.
  std::size_t exact_max_targets = kTspExactMaxTargets;
  /// Candidate neighbours per node for 2-opt and Or-opt moves; ≥ 1.
  std::size_t neighbours = 12;
  /// Kicks of the iterated local search; 0 = local search only. The default
  /// is 2·n clamped to [500, 5000].
  std::size_t perturbations = kAutoPerturbations;
  /// The kicks stop early after this many in a row found nothing cheaper;
  /// ≥ 1. The default is max(250, 2·n), long against the usual wait between
  /// kicks that succeed, so it seldom stops a search that would still have
  /// improved (patience_count in tsp.cpp gives the measurements behind it).
  /// perturbations or more: never stop early.
  std::size_t patience = kAutoPatience;
  /// Seed of the kicks' generator (std::mt19937_64): fixed, so results repeat.
  std::uint64_t seed = 0x7ac4'5e1f'0000'0001ULL;

  static constexpr std::size_t kAutoPerturbations = static_cast<std::size_t>(-1);
  static constexpr std::size_t kAutoPatience = static_cast<std::size_t>(-1);
};

enum class TspMethod {
  kTrivial,     ///< a single target: nothing to decide
  kExact,       ///< Held–Karp optimum
  kHeuristic,   ///< local search result, strictly cheaper than the given order
  kGivenOrder,  ///< the search found nothing strictly cheaper than the input order
};

struct TspResult {
  std::vector<std::size_t> order;  ///< target indices 0 … n−1 in measurement sequence
  double cost = 0.0;               ///< total cost of `order` from the start, matrix unit
  double given_order_cost = 0.0;   ///< total cost of the input order 0, 1, …, n−1
  TspMethod method = TspMethod::kGivenOrder;
};

/// Orders the targets of `costs` (node_count ≥ 2, ≤ kTspMaxTargets + 1).
/// Throws std::invalid_argument for an empty problem (no target), too many
/// targets, invalid options, or a used cost that is negative or not finite.
TspResult solve_tsp(const TspCostMatrix& costs, const TspOptions& options = {});

/// The same for costs given as a callable over target_count + 1 nodes.
TspResult solve_tsp(std::size_t target_count, const TspCostFunction& cost,
                    const TspOptions& options = {});

/// Held–Karp on its own: the exact optimum for 1 ≤ n ≤ kTspExactLimit targets
/// (among equal-cost orders a fixed one; deterministic). Unlike solve_tsp it
/// does not prefer the given order on ties. Throws like solve_tsp, and for
/// n > kTspExactLimit.
TspResult solve_tsp_exact(const TspCostMatrix& costs);

/// Total cost of measuring the targets in `order` from the start, summed in
/// sequence. Throws std::invalid_argument unless `order` is a permutation of
/// 0 … n−1.
double tsp_path_cost(const TspCostMatrix& costs, std::span<const std::size_t> order);

}  // namespace tachy::core
