// SPDX-License-Identifier: Apache-2.0
// tachy-lab merge: combines the --json outputs of `support-mcs --shard i/n`
// runs into the object the unsharded run prints. Each shard holds whole
// tests, so per cell the counts add, the means combine weighted by count,
// and σ(d) is recomputed from the pooled sums: with n_k, m_k, s_k of shard k,
// Σd = Σ n_k·m_k and Σd² = Σ ((n_k − 1)·s_k² + n_k·m_k²). The integrity
// counts add, and coverage_2sigma is weighted by reported_good. wall_s is the
// largest shard's (the wall time when the shards ran side by side).
//
//   for i in $(seq 1 8); do tachy-lab support-mcs --json --shard $i/8 > shard-$i.json & done; wait
//   tachy-lab merge shard-*.json
#include <algorithm>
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
#include <vector>

#include "lab_command.hpp"

namespace tachy::lab {
namespace {

/// Table 5.4's error statistics of one reference, pooled over shards.
struct ErrorSums {
  double n = 0, sum = 0, sum_sq = 0;

  void add(double count, double mean, double sigma) {
    n += count;
    sum += count * mean;
    sum_sq += (count > 1 ? (count - 1) * sigma * sigma : 0.0) + count * mean * mean;
  }
  double mean() const { return n > 0 ? sum / n : 0.0; }
  double sigma() const { return n > 1 ? std::sqrt(std::max(0.0, (sum_sq - n * mean() * mean()) / (n - 1))) : 0.0; }
};

struct Pooled {
  ErrorSums virtual_corner, rounded;
  bool has_rounded = false;
  double support = 0;
  // Integrity counts: they add; coverage is over the results reported good.
  double runs = 0, reported_good = 0, refused = 0, wrong_but_good = 0, covered = 0;
  std::map<std::string, double> refused_codes;
  std::size_t order = 0;
  nlohmann::json key;
};

using Cells = std::map<std::vector<std::string>, Pooled>;

void pool(Cells& cells, const nlohmann::json& c, const std::vector<const char*>& key_fields) {
  std::vector<std::string> key;
  nlohmann::json key_json;
  for (const char* f : key_fields) {
    key.push_back(c.at(f).dump());
    key_json[f] = c.at(f);
  }
  auto& p = cells[key];
  if (p.key.is_null()) {
    p.order = cells.size();
    p.key = key_json;
  }
  if (c.contains("tests")) {
    const double n = c.at("tests").get<double>();
    p.virtual_corner.add(n, c.at("mean_error_m").get<double>(), c.at("d_sigma_m").get<double>());
    if (c.contains("mean_error_rounded_m")) {
      p.has_rounded = true;
      p.rounded.add(n, c.at("mean_error_rounded_m").get<double>(), c.at("d_sigma_rounded_m").get<double>());
    }
    p.support += n * c.at("support_distance_m").get<double>();
  }
  const double good = c.at("reported_good").get<double>();
  p.runs += c.at("runs").get<double>();
  p.reported_good += good;
  p.refused += c.at("refused").get<double>();
  p.wrong_but_good += c.at("wrong_but_good").get<double>();
  p.covered += good * c.at("coverage_2sigma").get<double>();
  for (const auto& [code, count] : c.at("refused_codes").items()) p.refused_codes[code] += count.get<double>();
}

nlohmann::json pooled_array(const Cells& cells, bool table_5_4) {
  std::vector<const Pooled*> ordered;
  for (const auto& [key, p] : cells) ordered.push_back(&p);
  std::sort(ordered.begin(), ordered.end(), [](const Pooled* a, const Pooled* b) { return a->order < b->order; });
  const auto count = [](double x) { return static_cast<std::size_t>(std::llround(x)); };
  nlohmann::json out = nlohmann::json::array();
  for (const Pooled* p : ordered) {
    nlohmann::json c = p->key;
    if (table_5_4) {
      c["tests"] = count(p->virtual_corner.n);
      c["mean_error_m"] = p->virtual_corner.mean();
      c["d_sigma_m"] = p->virtual_corner.sigma();
      c["support_distance_m"] = p->virtual_corner.n > 0 ? p->support / p->virtual_corner.n : 0.0;
      if (p->has_rounded) {
        c["mean_error_rounded_m"] = p->rounded.mean();
        c["d_sigma_rounded_m"] = p->rounded.sigma();
      }
    }
    c["runs"] = count(p->runs);
    c["reported_good"] = count(p->reported_good);
    c["refused"] = count(p->refused);
    nlohmann::json codes = nlohmann::json::object();
    for (const auto& [code, n] : p->refused_codes) codes[code] = count(n);
    c["refused_codes"] = codes;
    c["wrong_but_good"] = count(p->wrong_but_good);
    c["coverage_2sigma"] = p->reported_good > 0 ? p->covered / p->reported_good : 0.0;
    out.push_back(std::move(c));
  }
  return out;
}

nlohmann::json merge_files(const std::vector<std::string>& files) {
  Cells cells, adversarial;
  nlohmann::json reference;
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
    if (doc.contains("reference")) reference = doc["reference"];
    try {
      for (const auto& c : doc["cells"]) pool(cells, c, {"angle", "surface", "noise", "method"});
      for (const auto& c : doc.value("adversarial", nlohmann::json::array())) {
        pool(adversarial, c, {"case", "backdrop_behind_m", "face", "method"});
      }
    } catch (const nlohmann::json::exception& e) {
      throw std::runtime_error(path + ": not a support-mcs --json cell: " + e.what());
    }
  }
  nlohmann::json out;
  out["cells"] = pooled_array(cells, true);
  out["adversarial"] = pooled_array(adversarial, false);
  if (!reference.is_null()) out["reference"] = reference;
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
