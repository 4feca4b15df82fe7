// SPDX-License-Identifier: Apache-2.0
// Measurement-order planner (thesis 6.1.6): compute time, quality against a
// reference measured in the same run, and the slew time it saves.
//
//   BM_TspSolve/<n>/<instance>   solve_tsp on random instances (0 = points in
//       a square with Euclidean costs, 1 = slew times between random
//       directions). Counters: gap = cost / best of 100 random-restart 2-opt
//       runs − 1 (negative: better than the reference), reference_ms = time
//       of that reference, speedup = reference time / solve time.
//   BM_TspCostMatrix/<n>         building the slew-time matrix (baseline).
//   BM_TspRoomSamples/<n>        samples scattered over the visible surfaces
//       of a room, in clusters (the CAD-guided samples of thesis 6.1.5).
//       Counters: ratio = tsp slew time / mean slew time of 100 random
//       orders; ratio_given = tsp / the picking order; ratio_great_circle =
//       slew time of the order optimised for great-circle distance (the
//       thesis' metric, eqn. 6.9) / random; saved_s = random − tsp seconds.
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

#include "tachy/core/tsp.hpp"
#include "tachy/core/tsp_reference.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"

namespace {

using tachy::core::Direction;
using tachy::core::TspCostMatrix;

// ≈ 90°/s, 115°/s², 0.3 s to settle: the range of current robotic total stations.
const tachy::hal::ServoModel kServo{{1.6, 2.0}, {1.6, 2.0}, std::chrono::duration<double>(0.3)};

double uniform(std::mt19937_64& rng, double low, double high) {
  return std::uniform_real_distribution<double>(low, high)(rng);
}

TspCostMatrix random_instance(std::size_t n, int kind, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  if (kind == 1) {
    std::vector<Direction> targets(n);
    const Direction start{uniform(rng, 0.0, tachy::geometry::kTwoPi), uniform(rng, 0.5, 2.6)};
    for (auto& d : targets) d = {uniform(rng, 0.0, tachy::geometry::kTwoPi), uniform(rng, 0.5, 2.6)};
    return tachy::core::pointing_cost_matrix(start, targets, kServo);
  }
  std::vector<Eigen::Vector2d> points(n + 1);
  for (auto& p : points) p = {uniform(rng, 0.0, 100.0), uniform(rng, 0.0, 100.0)};
  TspCostMatrix costs(n + 1);
  for (std::size_t i = 0; i <= n; ++i) {
    for (std::size_t j = 0; j <= n; ++j) costs(i, j) = (points[i] - points[j]).norm();
  }
  return costs;
}

void BM_TspSolve(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const int kind = static_cast<int>(state.range(1));
  const auto costs = random_instance(n, kind, 1000 + n);
  tachy::core::TspResult result;
  for (auto _ : state) {
    result = tachy::core::solve_tsp(costs);
    // A pointer, not the double: g++ miscompiles DoNotOptimize on a
    // non-const double lvalue (google/benchmark issue #903).
    benchmark::DoNotOptimize(result.order.data());
  }
  const double cost = result.cost;
  const auto started = std::chrono::steady_clock::now();
  const double reference = tachy::core::best_random_restart_two_opt(costs, 100, 1000 + n);
  const double reference_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  state.counters["gap"] = cost / reference - 1.0;
  state.counters["reference_ms"] = reference_s * 1e3;
  state.counters["speedup"] =
      benchmark::Counter(reference_s, benchmark::Counter::kIsIterationInvariantRate);  // reference / solve time
}
BENCHMARK(BM_TspSolve)->ArgsProduct({{40, 200}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_TspCostMatrix(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  std::mt19937_64 rng(7);
  std::vector<Direction> targets(n);
  for (auto& d : targets) d = {uniform(rng, 0.0, tachy::geometry::kTwoPi), uniform(rng, 0.5, 2.6)};
  for (auto _ : state) {
    auto costs = tachy::core::pointing_cost_matrix({0.0, tachy::geometry::kPi / 2}, targets, kServo);
    benchmark::DoNotOptimize(costs);
  }
}
BENCHMARK(BM_TspCostMatrix)->Arg(40)->Arg(200)->Unit(benchmark::kMillisecond);

// A 7 × 5 × 2.8 m room with the instrument at (2.2, 1.6, 1.5); samples come
// in clusters on the surfaces a corner registration would pick from: patches
// on the four walls, the floor and the ceiling, visited in picking order
// (cluster by cluster, the way a greedy per-polygon picker emits them).
std::vector<Direction> room_samples(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  const Eigen::Vector3d instrument(2.2, 1.6, 1.5);
  struct Patch {
    Eigen::Vector3d corner, u, v;  // corner + s·u + t·v, s, t ∈ [0, 1]
  };
  const std::vector<Patch> patches{
      {{0.5, 5.0, 0.4}, {1.5, 0.0, 0.0}, {0.0, 0.0, 1.8}},  // north wall, left
      {{4.5, 5.0, 0.6}, {2.0, 0.0, 0.0}, {0.0, 0.0, 1.5}},  // north wall, right
      {{7.0, 1.0, 0.5}, {0.0, 3.0, 0.0}, {0.0, 0.0, 2.0}},  // east wall
      {{1.0, 0.0, 0.8}, {3.5, 0.0, 0.0}, {0.0, 0.0, 1.2}},  // south wall
      {{0.0, 0.8, 0.3}, {0.0, 3.2, 0.0}, {0.0, 0.0, 2.2}},  // west wall
      {{1.5, 2.5, 0.0}, {3.0, 0.0, 0.0}, {0.0, 2.0, 0.0}},  // floor
      {{1.0, 1.0, 2.8}, {4.5, 0.0, 0.0}, {0.0, 3.0, 0.0}},  // ceiling
  };
  std::vector<Direction> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const Patch& patch = patches[k * patches.size() / n];
    const Eigen::Vector3d p = patch.corner + uniform(rng, 0.0, 1.0) * patch.u + uniform(rng, 0.0, 1.0) * patch.v;
    const auto polar = tachy::geometry::polar_from_xyz(p - instrument);
    out.push_back({polar.hz_rad, polar.v_rad});
  }
  return out;
}

void BM_TspRoomSamples(benchmark::State& state) {
  const auto n = static_cast<std::size_t>(state.range(0));
  const auto targets = room_samples(n, 2000 + n);
  const Direction start{0.0, tachy::geometry::kPi / 2};
  const auto slew = tachy::core::pointing_cost_matrix(start, targets, kServo);
  tachy::core::TspResult result;
  for (auto _ : state) {
    result = tachy::core::solve_tsp(slew);
    benchmark::DoNotOptimize(result.order.data());
  }
  std::mt19937_64 rng(3);
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  double random_sum = 0.0;
  constexpr int kRandomOrders = 100;
  for (int k = 0; k < kRandomOrders; ++k) {
    std::shuffle(order.begin(), order.end(), rng);
    random_sum += tachy::core::tsp_path_cost(slew, order);
  }
  const double random_cost = random_sum / kRandomOrders;
  const auto arc = tachy::core::pointing_cost_matrix(start, targets, kServo, tachy::core::PointingMetric::kGreatCircle);
  const auto by_arc = tachy::core::solve_tsp(arc);
  state.counters["tsp_s"] = result.cost;
  state.counters["random_s"] = random_cost;
  state.counters["saved_s"] = random_cost - result.cost;
  state.counters["ratio"] = result.cost / random_cost;
  state.counters["ratio_given"] = result.cost / result.given_order_cost;
  state.counters["ratio_great_circle"] = tachy::core::tsp_path_cost(slew, by_arc.order) / random_cost;
}
BENCHMARK(BM_TspRoomSamples)->Arg(30)->Arg(60)->Arg(120)->Arg(250)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
