// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/tsp_reference.hpp"

#include <algorithm>
#include <cstddef>
#include <limits>
#include <numeric>
#include <random>
#include <vector>

namespace tachy::core {

double best_random_restart_two_opt(const TspCostMatrix& costs, int restarts, std::uint64_t seed) {
  const std::size_t n = costs.target_count();
  const std::size_t end = n + 1;  // a free end node: the path is open
  const auto edge = [&](std::size_t a, std::size_t b) { return b == end ? 0.0 : costs(a, b); };
  std::mt19937_64 rng(seed);
  double best = std::numeric_limits<double>::infinity();
  std::vector<std::size_t> path(n + 2);
  std::vector<std::size_t> order(n);
  for (int restart = 0; restart < restarts; ++restart) {
    path.front() = 0;
    std::iota(path.begin() + 1, path.end() - 1, std::size_t{1});
    path.back() = end;
    std::shuffle(path.begin() + 1, path.end() - 1, rng);
    bool improved = true;
    while (improved) {
      improved = false;
      for (std::size_t i = 1; i < n; ++i) {
        for (std::size_t j = i + 1; j <= n; ++j) {
          const double gain = edge(path[i - 1], path[i]) + edge(path[j], path[j + 1]) -
                              edge(path[i - 1], path[j]) - edge(path[i], path[j + 1]);
          if (gain > 1e-12) {
            std::reverse(path.begin() + static_cast<std::ptrdiff_t>(i),
                         path.begin() + static_cast<std::ptrdiff_t>(j + 1));
            improved = true;
          }
        }
      }
    }
    for (std::size_t k = 1; k <= n; ++k) order[k - 1] = path[k] - 1;
    best = std::min(best, tsp_path_cost(costs, order));
  }
  return best;
}

}  // namespace tachy::core
