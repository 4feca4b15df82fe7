// SPDX-License-Identifier: Apache-2.0
// `tachy-lab bench`: every figure beside a baseline measured in the same run
// (docs/DESIGN.md §7: ratios, never wall-clock limits), and the target
// where there is one. The parts live in bench_*.cpp.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace tachy::lab {

struct BenchFigure {
  std::string name;  ///< stable key, e.g. "protocol.ping.p99.64_clients"
  double value = 0.0;
  std::string unit;
  double baseline = 0.0;      ///< same unit as value
  std::string baseline_what;  ///< what the baseline is
  std::optional<double> target;  ///< the target the figure must meet, same unit
  bool higher_is_better = false;  ///< decides which side of the target passes
  double ratio() const { return value / baseline; }
};

struct BenchSettings {
  bool quick = false;  ///< fewer repetitions and no full studies: a smoke test
  std::string self;    ///< this program, for the parts run as subprocesses
};

class BenchReport {
 public:
  void add(BenchFigure figure) { figures_.push_back(std::move(figure)); }
  const std::vector<BenchFigure>& figures() const { return figures_; }
  /// Free-form facts about the run (machine, load, sizes), printed and in JSON.
  void note(const std::string& key, nlohmann::json value) { notes_[key] = std::move(value); }

  nlohmann::json to_json() const;
  void print() const;

 private:
  std::vector<BenchFigure> figures_;
  nlohmann::json notes_ = nlohmann::json::object();
};

/// CPU time of the calling thread, seconds: per-core rates on a shared machine.
double thread_cpu_seconds();

// The parts, in the order the report lists them.
void bench_protocol(BenchReport& report, const BenchSettings& settings);
void bench_geometry(BenchReport& report, const BenchSettings& settings);
void bench_beam(BenchReport& report, const BenchSettings& settings);
void bench_tsp(BenchReport& report, const BenchSettings& settings);
void bench_registration(BenchReport& report, const BenchSettings& settings);
void bench_studies(BenchReport& report, const BenchSettings& settings);

}  // namespace tachy::lab
