// SPDX-License-Identifier: Apache-2.0
// Measurement-order planning on slew times between random directions
// (servo ≈ 90°/s, 115°/s², 0.3 s settle): at n = 13 the heuristic against
// Held–Karp (time, and cost: ratio − 1 is the gap to the optimum), at n = 40
// and 200 solve_tsp against the best of 100 random-restart 2-opt runs.
#include <fmt/format.h>

#include <chrono>
#include <random>
#include <vector>

#include "bench_report.hpp"
#include "tachy/core/tsp.hpp"
#include "tachy/core/tsp_reference.hpp"
#include "tachy/geometry/angles.hpp"

namespace tachy::lab {
namespace {

const hal::ServoModel kServo{{1.6, 2.0}, {1.6, 2.0}, std::chrono::duration<double>(0.3)};

core::TspCostMatrix slew_instance(std::size_t n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> hz(0.0, geometry::kTwoPi), v(0.5, 2.6);
  std::vector<core::Direction> targets(n);
  for (auto& d : targets) d = {hz(rng), v(rng)};
  return core::pointing_cost_matrix({hz(rng), v(rng)}, targets, kServo);
}

// CPU seconds of f(), and its result.
template <typename F>
auto timed(F f, double& seconds) {
  const double started = thread_cpu_seconds();
  auto result = f();
  seconds = thread_cpu_seconds() - started;
  return result;
}

}  // namespace

void bench_tsp(BenchReport& report, const BenchSettings& settings) {
  const int instances = settings.quick ? 2 : 8;
  {
    double heuristic_s = 0.0, exact_s = 0.0, heuristic_cost = 0.0, exact_cost = 0.0;
    core::TspOptions heuristic;
    heuristic.exact_max_targets = 0;
    for (int k = 0; k < instances; ++k) {
      const auto costs = slew_instance(13, 100 + k);
      double s = 0.0;
      heuristic_cost += timed([&] { return core::solve_tsp(costs, heuristic); }, s).cost;
      heuristic_s += s;
      exact_cost += timed([&] { return core::solve_tsp_exact(costs); }, s).cost;
      exact_s += s;
    }
    const std::string what = fmt::format("Held-Karp optimum, n = 13, mean of {} instances", instances);
    report.add({"tsp.n13.heuristic_time", 1e3 * heuristic_s / instances, "ms", 1e3 * exact_s / instances, what,
                std::nullopt, false});
    report.add({"tsp.n13.heuristic_cost", heuristic_cost / instances, "s", exact_cost / instances, what,
                std::nullopt, false});
  }
  for (const std::size_t n : {std::size_t{40}, std::size_t{200}}) {
    double solve_s = 0.0, reference_s = 0.0, solve_cost = 0.0, reference_cost = 0.0;
    const int runs = settings.quick ? 1 : 4;
    for (int k = 0; k < runs; ++k) {
      const auto costs = slew_instance(n, 1000 + n + k);
      double s = 0.0;
      solve_cost += timed([&] { return core::solve_tsp(costs); }, s).cost;
      solve_s += s;
      reference_cost += timed([&] { return core::best_random_restart_two_opt(costs, 100, 1000 + n); }, s);
      reference_s += s;
    }
    const std::string what = fmt::format("best of 100 random-restart 2-opt, n = {}, mean of {} instances", n, runs);
    report.add({fmt::format("tsp.n{}.time", n), 1e3 * solve_s / runs, "ms", 1e3 * reference_s / runs, what,
                std::nullopt, false});
    report.add({fmt::format("tsp.n{}.cost", n), solve_cost / runs, "s", reference_cost / runs, what, std::nullopt,
                false});
  }
}

}  // namespace tachy::lab
