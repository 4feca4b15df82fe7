// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/tsp.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace tachy::core {
namespace {

// Node ids fit 32 bits comfortably (kTspMaxTargets + 2 nodes); halves the
// memory of paths and neighbour lists against size_t.
using Node = std::uint32_t;
static_assert(kTspMaxTargets + 2 < std::numeric_limits<Node>::max());

// Costs whose two directions differ by at most this fraction of the largest
// cost count as symmetric: exact in theory (great-circle distance, slew time),
// they differ in the last bits once rounding (or FMA contraction) enters.
constexpr double kSymmetryTolerance = 1e-13;
// A move must gain more than this fraction of the largest cost. It keeps the
// search from cycling on rounding noise, and it exceeds the largest error the
// symmetric shortcut can make (n · kSymmetryTolerance at n = kTspMaxTargets),
// so every accepted move strictly lowers the true cost and the search ends.
constexpr double kImprovementTolerance = 1e-8;
// Longest segment a kick moves: keeps kicks local, where 2-opt and Or-opt on
// neighbour lists can repair or exploit them.
constexpr std::size_t kMaxKickSegment = 30;

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("tsp: " + what); }

void check_cost(double cost, std::size_t from_node, std::size_t to_node) {
  if (!std::isfinite(cost) || cost < 0.0) {
    fail(fmt::format("cost from node {} to node {} is {}; every cost must be finite and >= 0", from_node,
                     to_node, cost));
  }
}

void check_target_count(std::size_t target_count) {
  if (target_count == 0) fail("no targets to order (a problem needs the start node and at least one target)");
  if (target_count > kTspMaxTargets) {
    fail(fmt::format("{} targets exceed the bound of {} (kTspMaxTargets)", target_count, kTspMaxTargets));
  }
}

void check_options(const TspOptions& options) {
  if (options.exact_max_targets > kTspExactLimit) {
    fail(fmt::format("exact_max_targets {} exceeds the Held-Karp limit of {}", options.exact_max_targets,
                     kTspExactLimit));
  }
  if (options.neighbours == 0) fail("neighbours must be at least 1");
  if (options.patience == 0) fail("patience must be at least 1 kick");
}

// Checks every cost a solution can use: from any node into any target.
void check_matrix(const TspCostMatrix& costs) {
  check_target_count(costs.target_count());
  const std::size_t nodes = costs.node_count();
  for (std::size_t from = 0; from < nodes; ++from) {
    for (std::size_t to = 1; to < nodes; ++to) {
      if (from != to) check_cost(costs(from, to), from, to);
    }
  }
}

struct MatrixCost {
  const TspCostMatrix* matrix;
  double operator()(std::size_t from, std::size_t to) const { return (*matrix)(from, to); }
};

struct FunctionCost {
  const TspCostFunction* function;
  double operator()(std::size_t from, std::size_t to) const { return (*function)(from, to); }
};

// What the local search reads: the cost of an edge of its path, where the
// path ends at a virtual node (n + 1) reached at zero cost from anywhere.
//
// For a cost matrix, a copy with that node's column appended: the search
// reads a few hundred edges per node it looks at, and a padded row-major
// table makes each of them one load, with no branch for the end node and no
// indirection through the caller's matrix (measured: the same moves in
// 0.75 of the time at n = 30 … 250). (n+1)·(n+2) doubles, at most
// kTspDenseMaxTargets + 1 rows (8.4 MB), the size of the matrix itself.
class PaddedMatrixEdges {
 public:
  explicit PaddedMatrixEdges(const TspCostMatrix& costs)
      : stride_(costs.node_count() + 1), values_(costs.node_count() * stride_, 0.0) {
    for (std::size_t from = 0; from < costs.node_count(); ++from) {
      for (std::size_t to = 0; to < costs.node_count(); ++to) values_[from * stride_ + to] = costs(from, to);
    }
  }
  double operator()(std::size_t from, std::size_t to) const { return values_[from * stride_ + to]; }

 private:
  std::size_t stride_;
  std::vector<double> values_;
};

// The same for costs too many to cache (the callable overload above
// kTspDenseMaxTargets): the end node is tested on every read.
template <class Cost>
struct EndPaddedEdges {
  const Cost* cost;
  std::size_t end;
  double operator()(std::size_t from, std::size_t to) const { return to == end ? 0.0 : (*cost)(from, to); }
};

// Cost of visiting target nodes `nodes` in sequence from the start, summed
// left to right (the same order Held–Karp accumulates in, so equal paths get
// bit-identical costs).
template <class Cost>
double nodes_cost(const Cost& cost, const std::vector<Node>& nodes) {
  double total = 0.0;
  std::size_t previous = 0;
  for (const Node node : nodes) {
    total += cost(previous, node);
    previous = node;
  }
  return total;
}

std::vector<Node> given_nodes(std::size_t target_count) {
  std::vector<Node> nodes(target_count);
  for (std::size_t k = 0; k < target_count; ++k) nodes[k] = static_cast<Node>(k + 1);
  return nodes;
}

std::vector<Node> held_karp(const TspCostMatrix& costs) {
  const std::size_t n = costs.target_count();
  const std::size_t subsets = std::size_t{1} << n;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // best[mask·n + last]: cheapest path from the start through exactly the
  // targets in mask (bit k = target node k+1), ending at `last`.
  std::vector<double> best(subsets * n, kInf);
  std::vector<std::uint8_t> parent(subsets * n, 0);
  for (std::size_t k = 0; k < n; ++k) best[(std::size_t{1} << k) * n + k] = costs(0, k + 1);
  // Masks grow, so every subset is final before its supersets read it.
  for (std::size_t mask = 1; mask < subsets; ++mask) {
    for (std::size_t last = 0; last < n; ++last) {
      const double here = best[mask * n + last];
      if (here == kInf) continue;  // last not in mask
      for (std::size_t next = 0; next < n; ++next) {
        if ((mask >> next) & 1U) continue;
        const std::size_t slot = (mask | (std::size_t{1} << next)) * n + next;
        const double candidate = here + costs(last + 1, next + 1);
        if (candidate < best[slot]) {
          best[slot] = candidate;
          parent[slot] = static_cast<std::uint8_t>(last);
        }
      }
    }
  }
  std::size_t mask = subsets - 1;
  std::size_t last = 0;
  for (std::size_t k = 1; k < n; ++k) {
    if (best[mask * n + k] < best[mask * n + last]) last = k;
  }
  std::vector<Node> nodes(n);
  for (std::size_t slot = n; slot-- > 0;) {
    nodes[slot] = static_cast<Node>(last + 1);
    const std::size_t previous = parent[mask * n + last];
    mask &= ~(std::size_t{1} << last);
    last = previous;
  }
  return nodes;
}

// Candidate lists and the facts about the costs that the local search needs.
struct Candidates {
  std::size_t per_node = 0;
  std::vector<Node> neighbours;  // row per node 0 … n, per_node target nodes, cheapest first
  bool symmetric = false;        // cost(i, j) ≈ cost(j, i) for all targets i, j
  double max_cost = 0.0;
};

// Reads every usable cost once in each direction (so this is also where the
// callable overload's costs are validated) and keeps, per node, the targets
// cheapest to connect to in either direction.
template <class Cost>
Candidates find_candidates(const Cost& cost, std::size_t n, std::size_t neighbours) {
  Candidates out;
  out.per_node = std::min(neighbours, n - 1);
  out.neighbours.resize((n + 1) * out.per_node);
  std::vector<std::pair<double, Node>> row;
  row.reserve(n);
  double max_asymmetry = 0.0;
  const auto keep = [&](std::size_t node) {
    const auto cut = row.begin() + static_cast<std::ptrdiff_t>(out.per_node);
    // Pairs compare by cost, then node id: ties resolve the same way every run.
    std::nth_element(row.begin(), cut, row.end());
    std::sort(row.begin(), cut);
    for (std::size_t k = 0; k < out.per_node; ++k) out.neighbours[node * out.per_node + k] = row[k].second;
  };
  for (std::size_t to = 1; to <= n; ++to) {
    const double c = cost(0, to);
    check_cost(c, 0, to);
    out.max_cost = std::max(out.max_cost, c);
    row.emplace_back(c, static_cast<Node>(to));
  }
  keep(0);
  for (std::size_t from = 1; from <= n; ++from) {
    row.clear();
    for (std::size_t to = 1; to <= n; ++to) {
      if (to == from) continue;
      const double there = cost(from, to);
      const double back = cost(to, from);
      check_cost(there, from, to);
      check_cost(back, to, from);
      out.max_cost = std::max(out.max_cost, there);
      max_asymmetry = std::max(max_asymmetry, std::abs(there - back));
      row.emplace_back(there + back, static_cast<Node>(to));
    }
    keep(from);
  }
  out.symmetric = max_asymmetry <= kSymmetryTolerance * out.max_cost;
  return out;
}

// Open-path local search. The path is stored with both ends pinned:
// path[0] = the start (node 0) and path[n+1] = a virtual end node reached at
// zero cost from anywhere, so moves at the tail need no special cases.
// `Edges` prices an edge of that path (PaddedMatrixEdges, EndPaddedEdges).
template <class Edges>
class PathSearch {
 public:
  struct State {
    std::vector<Node> path;
    std::vector<std::size_t> position;  // position[node] = index in path
    // Prefix sums of forward and backward edge costs along the path, used to
    // price a reversed segment when costs are asymmetric (empty otherwise).
    std::vector<double> forward;
    std::vector<double> backward;
    double cost = 0.0;  // kept up to date with each move's (rounded) delta
  };

  PathSearch(const Edges& edges, std::size_t n, const Candidates& candidates)
      : edges_(edges),
        n_(n),
        end_(static_cast<Node>(n + 1)),
        candidates_(candidates),
        tolerance_(kImprovementTolerance * candidates.max_cost),
        queued_(n + 2, false),
        queue_(n + 2, 0) {}

  void assign(const std::vector<Node>& targets) {
    state_.path.assign(1, 0);
    state_.path.insert(state_.path.end(), targets.begin(), targets.end());
    state_.path.push_back(end_);
    state_.position.assign(n_ + 2, 0);
    update_positions(0, n_ + 1);
    if (!candidates_.symmetric) {
      state_.forward.assign(n_ + 1, 0.0);
      state_.backward.assign(n_ + 1, 0.0);
      update_prefix(1);
    }
    state_.cost = nodes_cost(edges_, targets);
    for (const Node node : state_.path) push(node);
  }

  const State& state() const { return state_; }
  void restore(const State& saved) { state_ = saved; }
  double cost() const { return state_.cost; }
  double tolerance() const { return tolerance_; }

  std::vector<Node> targets() const { return std::vector<Node>(state_.path.begin() + 1, state_.path.end() - 1); }

  // Applies the best improving move around each queued node until none is
  // left. Nodes touched by a move are queued again ("don't-look bits").
  void optimise() {
    while (queue_size_ > 0) {
      const Node node = queue_[queue_head_];
      queue_head_ = (queue_head_ + 1) % queue_.size();
      --queue_size_;
      queued_[node] = false;
      Move best;
      best.delta = -tolerance_;
      consider_reversals(node, best);
      consider_shifts(node, best);
      consider_swaps(node, best);
      switch (best.kind) {
        case Move::kNone: continue;
        case Move::kReverse: apply_reversal(best); break;
        case Move::kShift: apply_shift(best); break;
        case Move::kSwap: apply_swap(best); break;
      }
      push(node);
    }
  }

  // Exchanges two random segments B and D that have a segment C between
  // them (A B C D E → A D C B E; lengths ≤ kMaxKickSegment). Four edges
  // change, so no single move of the local search (which swaps only
  // adjacent segments) undoes it — the role the double bridge plays for
  // closed tours. Needs n ≥ 3.
  void kick(std::mt19937_64& rng) {
    auto& p = state_.path;
    const std::size_t max_segment = std::min(kMaxKickSegment, n_);
    const auto step = [&] { return 1 + static_cast<std::size_t>(rng() % max_segment); };
    const std::size_t a = 1 + static_cast<std::size_t>(rng() % (n_ - 2));
    const std::size_t b = std::min(a + step(), n_ - 1);
    const std::size_t c = std::min(b + step(), n_);
    const std::size_t d = std::min(c + step(), n_ + 1);
    state_.cost += edge(p[a - 1], p[c]) + edge(p[d - 1], p[b]) + edge(p[c - 1], p[a]) + edge(p[b - 1], p[d]) -
                   edge(p[a - 1], p[a]) - edge(p[b - 1], p[b]) - edge(p[c - 1], p[c]) - edge(p[d - 1], p[d]);
    const auto at = [&](std::size_t k) { return p.begin() + static_cast<std::ptrdiff_t>(k); };
    const std::size_t d_length = d - c;
    std::rotate(at(a), at(c), at(d));                        // A D B C E
    std::rotate(at(a + d_length), at(b + d_length), at(d));  // A D C B E
    update_positions(a, d - 1);
    update_prefix(a);
    const std::size_t c_start = a + d_length;
    const std::size_t b_start = d - (b - a);
    for (const std::size_t k : {a - 1, a, c_start - 1, c_start, b_start - 1, b_start, d - 1, d}) push(p[k]);
  }

 private:
  struct Move {
    enum Kind { kNone, kReverse, kShift, kSwap } kind = kNone;
    // reversal: segment [first, last]; shift: moved segment [first, last];
    // swap: segments [first, last) and [last, gap) trade places.
    std::size_t first = 0;
    std::size_t last = 0;
    std::size_t gap = 0;  // shift: insert between path[gap] and path[gap + 1]
    bool reversed = false;
    double delta = 0.0;
  };

  double edge(Node from, Node to) const { return edges_(from, to); }

  std::span<const Node> neighbours(Node node) const {
    return {candidates_.neighbours.data() + node * candidates_.per_node, candidates_.per_node};
  }

  // Change in total cost when the internal edges of [first, last] run backwards.
  double reversal_internal(std::size_t first, std::size_t last) const {
    if (candidates_.symmetric) return 0.0;
    return (state_.backward[last] - state_.backward[first]) - (state_.forward[last] - state_.forward[first]);
  }

  void consider_reversal(std::size_t first, std::size_t last, Move& best) const {
    if (first < 1 || first >= last || last > n_) return;
    const auto& p = state_.path;
    const double delta = edge(p[first - 1], p[last]) + edge(p[first], p[last + 1]) - edge(p[first - 1], p[first]) -
                         edge(p[last], p[last + 1]) + reversal_internal(first, last);
    if (delta < best.delta) best = Move{Move::kReverse, first, last, 0, false, delta};
  }

  // 2-opt: every reversal that puts `node` next to one of its candidates,
  // next to the start, or at the end of the path.
  void consider_reversals(Node node, Move& best) const {
    const std::size_t x = state_.position[node];
    const auto at = [&](std::size_t y) {
      if (y > x) {
        consider_reversal(x + 1, y, best);  // node → path[y]
        consider_reversal(x, y - 1, best);  // node → path[y], node moved
      } else if (y < x) {
        consider_reversal(y + 1, x, best);  // path[y] → node
        consider_reversal(y, x - 1, best);  // path[y] → node, path[y] moved
      }
    };
    for (const Node other : neighbours(node)) at(state_.position[other]);
    at(0);
    at(n_);
    at(n_ + 1);
  }

  // Or-opt: every segment of 1–3 targets with `node` at one end, moved either
  // way round into a gap next to one of node's candidates, after the start, or
  // to the end of the path.
  void consider_shifts(Node node, Move& best) const {
    const std::size_t x = state_.position[node];
    if (x == 0) return;  // the start stays first
    const auto& p = state_.path;
    for (std::size_t length = 1; length <= 3; ++length) {
      // The segment starts at node, or (for length > 1) ends at it.
      for (std::size_t variant = 0; variant < (length == 1 ? 1 : 2); ++variant) {
        if (variant == 1 && x < length) continue;
        const std::size_t first = variant == 0 ? x : x + 1 - length;
        const std::size_t last = first + length - 1;
        if (last > n_) continue;
        const Node before = p[first - 1];
        const Node after = p[last + 1];
        const Node head = p[first];
        const Node tail = p[last];
        const double removal = edge(before, after) - edge(before, head) - edge(tail, after);
        double turned = 0.0;  // internal change when the segment runs backwards
        for (std::size_t k = first + 1; k <= last; ++k) turned += edge(p[k], p[k - 1]) - edge(p[k - 1], p[k]);
        const auto gap_at = [&](std::size_t gap) {
          if (gap > n_ || (gap + 1 >= first && gap <= last)) return;  // inside or next to itself
          const Node a = p[gap];
          const Node b = p[gap + 1];
          const double base = removal - edge(a, b);
          const double ahead = base + edge(a, head) + edge(tail, b);
          if (ahead < best.delta) best = Move{Move::kShift, first, last, gap, false, ahead};
          if (length > 1) {
            const double behind = base + edge(a, tail) + edge(head, b) + turned;
            if (behind < best.delta) best = Move{Move::kShift, first, last, gap, true, behind};
          }
        };
        for (const Node other : neighbours(node)) {
          const std::size_t y = state_.position[other];
          gap_at(y);
          if (y > 0) gap_at(y - 1);
        }
        gap_at(0);
        gap_at(n_);
      }
    }
  }

  // Change in cost when [a, b) and [b, c) trade places (1 ≤ a < b < c ≤ n+1).
  // Both segments keep their direction, so this is exact for any costs.
  double swap_delta(std::size_t a, std::size_t b, std::size_t c) const {
    const auto& p = state_.path;
    return edge(p[a - 1], p[b]) + edge(p[c - 1], p[a]) + edge(p[b - 1], p[c]) - edge(p[a - 1], p[a]) -
           edge(p[b - 1], p[b]) - edge(p[c - 1], p[c]);
  }

  // Or-3opt: the segment after `node` trades places with the segment that
  // follows it, so that node is followed by one of its candidates and the
  // segment's old head is preceded by one of its own (or the path's tail).
  // O(K²) per node; the move asymmetric costs need most, since it never
  // reverses anything.
  void consider_swaps(Node node, Move& best) const {
    const std::size_t a = state_.position[node] + 1;
    if (a + 1 > n_) return;
    const auto& p = state_.path;
    const Node head = p[a];
    const double removed = edge(node, head);
    for (const Node next : neighbours(node)) {
      const std::size_t b = state_.position[next];
      // Only swaps whose first new edge is cheaper than the one it replaces
      // (the gain criterion of Lin–Kernighan): any improving swap passes it
      // from the point of view of at least one of the nodes it touches.
      if (b <= a || b > n_ || edge(node, next) >= removed) continue;
      const auto at = [&](std::size_t c) {
        if (c <= b || c > n_ + 1) return;
        const double delta = swap_delta(a, b, c);
        if (delta < best.delta) best = Move{Move::kSwap, a, b, c, false, delta};
      };
      for (const Node before : neighbours(head)) at(state_.position[before] + 1);
      at(n_ + 1);
    }
  }

  void apply_swap(const Move& move) {
    auto& p = state_.path;
    const std::size_t a = move.first;
    const std::size_t b = move.last;
    const std::size_t c = move.gap;
    std::rotate(p.begin() + static_cast<std::ptrdiff_t>(a), p.begin() + static_cast<std::ptrdiff_t>(b),
                p.begin() + static_cast<std::ptrdiff_t>(c));
    update_positions(a, c - 1);
    update_prefix(a);
    state_.cost += move.delta;
    const std::size_t moved = a + (c - b);  // where [a, b) starts now
    for (const std::size_t k : {a - 1, a, moved - 1, moved, c - 1, c}) push(p[k]);
  }

  void apply_reversal(const Move& move) {
    auto& p = state_.path;
    std::reverse(p.begin() + static_cast<std::ptrdiff_t>(move.first),
                 p.begin() + static_cast<std::ptrdiff_t>(move.last + 1));
    update_positions(move.first, move.last);
    update_prefix(move.first);
    state_.cost += move.delta;
    for (const std::size_t k : {move.first - 1, move.first, move.last, move.last + 1}) push(p[k]);
  }

  void apply_shift(const Move& move) {
    auto& p = state_.path;
    const std::size_t length = move.last - move.first + 1;
    const auto at = [&](std::size_t k) { return p.begin() + static_cast<std::ptrdiff_t>(k); };
    for (const std::size_t k : {move.first - 1, move.first, move.last, move.last + 1, move.gap, move.gap + 1}) {
      push(p[k]);
    }
    std::size_t low = 0;
    std::size_t high = 0;
    std::size_t placed = 0;  // where the segment starts afterwards
    if (move.gap > move.last) {
      std::rotate(at(move.first), at(move.last + 1), at(move.gap + 1));
      low = move.first;
      high = move.gap;
      placed = move.gap + 1 - length;
    } else {
      std::rotate(at(move.gap + 1), at(move.first), at(move.last + 1));
      low = move.gap + 1;
      high = move.last;
      placed = move.gap + 1;
    }
    if (move.reversed) std::reverse(at(placed), at(placed + length));
    update_positions(low, high);
    update_prefix(low);
    state_.cost += move.delta;
  }

  void update_positions(std::size_t low, std::size_t high) {
    for (std::size_t k = low; k <= high; ++k) state_.position[state_.path[k]] = k;
  }

  // Recomputes the prefix sums from path index `low` on. The backward term of
  // the first edge would be a move into the start, which is never used.
  void update_prefix(std::size_t low) {
    if (candidates_.symmetric) return;
    const auto& p = state_.path;
    for (std::size_t k = std::max<std::size_t>(low, 1); k <= n_; ++k) {
      state_.forward[k] = state_.forward[k - 1] + edge(p[k - 1], p[k]);
      state_.backward[k] = k == 1 ? 0.0 : state_.backward[k - 1] + edge(p[k], p[k - 1]);
    }
  }

  void push(Node node) {
    if (node == end_ || queued_[node]) return;
    queued_[node] = true;
    queue_[(queue_head_ + queue_size_) % queue_.size()] = node;
    ++queue_size_;
  }

  const Edges& edges_;
  std::size_t n_;
  Node end_;
  const Candidates& candidates_;
  double tolerance_;
  State state_;
  std::vector<bool> queued_;
  // FIFO of nodes to look at, a ring over n + 2 slots: a node is queued at
  // most once (queued_), so it never overflows.
  std::vector<Node> queue_;
  std::size_t queue_head_ = 0;
  std::size_t queue_size_ = 0;
};

template <class Cost>
std::vector<Node> nearest_neighbour(const Cost& cost, std::size_t n) {
  std::vector<Node> left = given_nodes(n);
  std::vector<Node> nodes;
  nodes.reserve(n);
  std::size_t current = 0;
  while (!left.empty()) {
    std::size_t pick = 0;
    double pick_cost = cost(current, left[0]);
    for (std::size_t k = 1; k < left.size(); ++k) {
      const double c = cost(current, left[k]);
      if (c < pick_cost || (c == pick_cost && left[k] < left[pick])) {
        pick = k;
        pick_cost = c;
      }
    }
    current = left[pick];
    nodes.push_back(left[pick]);
    left[pick] = left.back();
    left.pop_back();
  }
  return nodes;
}

std::size_t perturbation_count(const TspOptions& options, std::size_t n) {
  if (options.perturbations != TspOptions::kAutoPerturbations) return options.perturbations;
  // 2·n kicks, at least 500 (cheap for small n, and enough to reach the
  // Held–Karp optimum on random 9–13 target instances), at most 5000 (each
  // kick costs O(n) to keep or restore the path). Measured: ≈ 8 ms for
  // n = 200, 0.6 % (slew time) to 5 % (Euclidean) cheaper than the best of
  // 100 random-restart 2-opt runs.
  return std::clamp<std::size_t>(2 * n, 500, 5000);
}

std::size_t patience_count(const TspOptions& options, std::size_t n) {
  if (options.patience != TspOptions::kAutoPatience) return options.patience;
  // Kicks succeed rarely and at random (with the default budget about 1 kick
  // per instance keeps anything at n = 30, about 9 at n = 200), so a run of
  // idle kicks says the search has settled only when it is long against the
  // usual wait between successes. Measured on 100 random instances per n and
  // kind (Euclidean, slew time, room samples), stopping after 250 idle kicks:
  // at n ≤ 13 nothing changes (the longest idle run before a success was 99
  // kicks); at n = 30 at most 5 of 100 instances end dearer, their summed
  // cost rises by ≤ 0.013 %, and the search runs ≈ 270 kicks instead of 500
  // (half the instances find their best within the first 5). At large n the
  // search still succeeds near the end of its budget, so the patience grows
  // as 2·n and from n = 250 on it never stops the search early.
  return std::max<std::size_t>(250, 2 * n);
}

template <class Cost, class Edges>
std::vector<Node> iterated_local_search(const Cost& cost, const Edges& edges, std::size_t n,
                                        const Candidates& candidates, const TspOptions& options) {
  PathSearch<Edges> search(edges, n, candidates);
  // Two deterministic starts; the given order keeps its own local optimum in
  // play, so an already good input is refined rather than replaced.
  search.assign(nearest_neighbour(cost, n));
  search.optimise();
  auto best = search.state();
  search.assign(given_nodes(n));
  search.optimise();
  if (search.cost() < best.cost) best = search.state();
  search.restore(best);

  std::mt19937_64 rng(options.seed);
  const std::size_t kicks = n >= 3 ? perturbation_count(options, n) : 0;
  const std::size_t patience = patience_count(options, n);
  // Classic iterated local search: stop after `patience` kicks in a row kept
  // nothing (or when the kicks are used up).
  std::size_t idle = 0;
  for (std::size_t k = 0; k < kicks && idle < patience; ++k) {
    search.kick(rng);
    search.optimise();
    if (search.cost() < best.cost - search.tolerance()) {
      best = search.state();
      idle = 0;
    } else {
      search.restore(best);
      ++idle;
    }
  }
  return search.targets();
}

template <class Cost>
std::vector<Node> heuristic(const Cost& cost, std::size_t n, const TspOptions& options) {
  const Candidates candidates = find_candidates(cost, n, options.neighbours);
  if constexpr (std::is_same_v<Cost, MatrixCost>) {
    const PaddedMatrixEdges edges(*cost.matrix);
    return iterated_local_search(cost, edges, n, candidates, options);
  } else {
    const EndPaddedEdges<Cost> edges{&cost, n + 1};
    return iterated_local_search(cost, edges, n, candidates, options);
  }
}

TspResult finish(std::vector<Node> nodes, double cost, double given_cost, TspMethod method) {
  TspResult result;
  result.given_order_cost = given_cost;
  // Never worse than the input: keep it unless the search is strictly cheaper.
  if (method != TspMethod::kTrivial && !(cost < given_cost)) {
    nodes = given_nodes(nodes.size());
    cost = given_cost;
    method = TspMethod::kGivenOrder;
  }
  result.order.reserve(nodes.size());
  for (const Node node : nodes) result.order.push_back(node - 1);
  result.cost = cost;
  result.method = method;
  return result;
}

template <class Cost>
TspResult solve_checked(const Cost& cost, std::size_t n, const TspOptions& options,
                        const TspCostMatrix* matrix) {
  const std::vector<Node> given = given_nodes(n);
  if (n == 1) return finish(given, cost(0, 1), cost(0, 1), TspMethod::kTrivial);
  if (matrix != nullptr && n <= options.exact_max_targets) {
    const std::vector<Node> nodes = held_karp(*matrix);
    return finish(nodes, nodes_cost(cost, nodes), nodes_cost(cost, given), TspMethod::kExact);
  }
  std::vector<Node> nodes = heuristic(cost, n, options);
  return finish(nodes, nodes_cost(cost, nodes), nodes_cost(cost, given), TspMethod::kHeuristic);
}

}  // namespace

TspCostMatrix::TspCostMatrix(std::size_t node_count)
    : node_count_(node_count), values_(node_count * node_count, 0.0) {}

TspCostMatrix::TspCostMatrix(std::size_t node_count, std::vector<double> row_major)
    : node_count_(node_count), values_(std::move(row_major)) {
  if (values_.size() != node_count_ * node_count_) {
    fail(fmt::format("cost matrix for {} nodes needs {} values, got {}", node_count_, node_count_ * node_count_,
                     values_.size()));
  }
}

TspCostMatrix pointing_cost_matrix(const Direction& start, std::span<const Direction> targets,
                                   const hal::ServoModel& servo, PointingMetric metric) {
  if (targets.size() > kTspMaxTargets) {
    fail(fmt::format("{} targets exceed the bound of {} (kTspMaxTargets)", targets.size(), kTspMaxTargets));
  }
  const std::size_t nodes = targets.size() + 1;
  TspCostMatrix costs(nodes);
  const auto direction = [&](std::size_t node) -> const Direction& {
    return node == 0 ? start : targets[node - 1];
  };
  for (std::size_t from = 0; from < nodes; ++from) {
    for (std::size_t to = 1; to < nodes; ++to) {
      if (from == to) continue;
      costs(from, to) = metric == PointingMetric::kSlewTime ? slew_cost_s(servo, direction(from), direction(to))
                                                            : great_circle_rad(direction(from), direction(to));
    }
  }
  return costs;
}

TspResult solve_tsp(const TspCostMatrix& costs, const TspOptions& options) {
  check_options(options);
  check_matrix(costs);
  return solve_checked(MatrixCost{&costs}, costs.target_count(), options, &costs);
}

TspResult solve_tsp(std::size_t target_count, const TspCostFunction& cost, const TspOptions& options) {
  check_options(options);
  check_target_count(target_count);
  if (!cost) fail("no cost function given");
  if (target_count <= kTspDenseMaxTargets) {
    TspCostMatrix costs(target_count + 1);
    for (std::size_t from = 0; from <= target_count; ++from) {
      for (std::size_t to = 1; to <= target_count; ++to) {
        if (from != to) costs(from, to) = cost(from, to);
      }
    }
    return solve_tsp(costs, options);
  }
  // Too large to cache: find_candidates reads (and checks) every cost first.
  return solve_checked(FunctionCost{&cost}, target_count, options, nullptr);
}

TspResult solve_tsp_exact(const TspCostMatrix& costs) {
  check_matrix(costs);
  const std::size_t n = costs.target_count();
  if (n > kTspExactLimit) {
    fail(fmt::format("{} targets exceed the Held-Karp limit of {} (kTspExactLimit)", n, kTspExactLimit));
  }
  const std::vector<Node> nodes = held_karp(costs);
  TspResult result;
  result.order.reserve(n);
  for (const Node node : nodes) result.order.push_back(node - 1);
  result.cost = nodes_cost(MatrixCost{&costs}, nodes);
  result.given_order_cost = nodes_cost(MatrixCost{&costs}, given_nodes(n));
  result.method = n == 1 ? TspMethod::kTrivial : TspMethod::kExact;
  return result;
}

double tsp_path_cost(const TspCostMatrix& costs, std::span<const std::size_t> order) {
  const std::size_t n = costs.target_count();
  if (order.size() != n) fail(fmt::format("order has {} entries for {} targets", order.size(), n));
  std::vector<bool> seen(n, false);
  std::vector<Node> nodes;
  nodes.reserve(n);
  for (const std::size_t target : order) {
    if (target >= n || seen[target]) {
      fail(fmt::format("order is not a permutation of the {} targets (bad or repeated index {})", n, target));
    }
    seen[target] = true;
    nodes.push_back(static_cast<Node>(target + 1));
  }
  return nodes_cost(MatrixCost{&costs}, nodes);
}

}  // namespace tachy::core
