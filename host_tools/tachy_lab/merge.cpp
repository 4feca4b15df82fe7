// SPDX-License-Identifier: Apache-2.0
// tachy-lab merge: combines the --json outputs of `support-mcs --shard i/n`
// runs into the object the unsharded run prints. Each shard holds whole
// tests, so per cell the counts add, the means combine weighted by count,
// and σ(d) is recomputed from the pooled sums: with n_k, m_k, s_k of shard k,
// Σd = Σ n_k·m_k and Σd² = Σ ((n_k − 1)·s_k² + n_k·m_k²). wall_s is the
// largest shard's (the wall time when the shards ran side by side).
//
//   for i in $(seq 1 8); do tachy-lab support-mcs --json --shard $i/8 > shard-$i.json & done; wait
//   tachy-lab merge shard-*.json
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "lab_command.hpp"

namespace tachy::lab {
namespace {

struct Pooled {
  double n = 0, sum = 0, sum_sq = 0, support = 0, covered = 0;
  std::size_t order = 0;
  nlohmann::json key;
};

nlohmann::json merge_files(const std::vector<std::string>& files) {
  std::map<std::tuple<std::string, std::string, std::string, std::string>, Pooled> cells;
  double wall = 0.0;
  for (const auto& path : files) {
    std::ifstream in(path);
    if (!in) throw std::runtime_error("cannot read " + path);
    nlohmann::json doc;
    try {
      doc = nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range for 1e5555
      throw std::runtime_error(path + " is not JSON: " + e.what());
    }
    if (!doc.is_object() || !doc.contains("cells") || !doc["cells"].is_array()) {
      throw std::runtime_error(path + ": expected a support-mcs --json object with \"cells\"");
    }
    wall = std::max(wall, doc.value("wall_s", 0.0));
    for (const auto& c : doc["cells"]) {
      const auto key = std::make_tuple(c.at("angle").get<std::string>(), c.at("surface").get<std::string>(),
                                       c.at("noise").get<std::string>(), c.at("method").get<std::string>());
      auto& p = cells[key];
      if (p.n == 0 && p.key.is_null()) {
        p.order = cells.size();
        p.key = {{"angle", std::get<0>(key)}, {"surface", std::get<1>(key)}, {"noise", std::get<2>(key)},
                 {"method", std::get<3>(key)}};
      }
      const double n = c.at("tests").get<double>();
      const double m = c.at("mean_error_m").get<double>();
      const double s = c.at("d_sigma_m").get<double>();
      p.n += n;
      p.sum += n * m;
      p.sum_sq += (n > 1 ? (n - 1) * s * s : 0.0) + n * m * m;
      p.support += n * c.at("support_distance_m").get<double>();
      p.covered += n * c.at("coverage_2sigma").get<double>();
    }
  }
  std::vector<const Pooled*> ordered;
  for (const auto& [key, p] : cells) ordered.push_back(&p);
  std::sort(ordered.begin(), ordered.end(), [](const Pooled* a, const Pooled* b) { return a->order < b->order; });
  nlohmann::json out;
  out["cells"] = nlohmann::json::array();
  for (const Pooled* p : ordered) {
    nlohmann::json c = p->key;
    const double mean = p->n > 0 ? p->sum / p->n : 0.0;
    const double var = p->n > 1 ? std::max(0.0, (p->sum_sq - p->n * mean * mean) / (p->n - 1)) : 0.0;
    c["tests"] = static_cast<std::size_t>(std::llround(p->n));
    c["mean_error_m"] = mean;
    c["d_sigma_m"] = std::sqrt(var);
    c["support_distance_m"] = p->n > 0 ? p->support / p->n : 0.0;
    c["coverage_2sigma"] = p->n > 0 ? p->covered / p->n : 0.0;
    out["cells"].push_back(std::move(c));
  }
  out["wall_s"] = wall;
  return out;
}

const LabCommandRegistration kRegistration{LabCommand{
    "merge", "combine the --json outputs of support-mcs --shard runs into one",
    [](CLI::App& sub) -> LabRun {
      auto files = std::make_shared<std::vector<std::string>>();
      sub.add_option("files", *files, "shard outputs (support-mcs --json --shard i/n)")->required()->check(
          CLI::ExistingFile);
      return [files] {
        std::printf("%s\n", merge_files(*files).dump().c_str());
        return 0;
      };
    }}};

}  // namespace
}  // namespace tachy::lab
