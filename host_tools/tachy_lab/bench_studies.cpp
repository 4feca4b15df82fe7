// SPDX-License-Identifier: Apache-2.0
// What runs as a subprocess of this very binary: the DH model refinement
// (dh-extract, its `refine_wall_s`) and, unless --quick, the full support-mcs
// and register-mcs studies, timed from outside. Baselines: the inline budget
// of docs/DESIGN.md §3 for the refinement; the same study on one thread for
// support-mcs; for register-mcs the instrument time its registrations would
// take on a real instrument (the virtual clock, summed over all tests).
#include <fmt/format.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "bench_report.hpp"

namespace tachy::lab {
namespace {

constexpr double kInlineBudget_s = 0.050;  // docs/DESIGN.md §3: long computations run inline, < 50 ms

struct Finished {
  nlohmann::json output;
  double wall_s = 0.0;
};

// Runs `self arguments` and parses its standard output as JSON.
Finished run_json(const BenchSettings& settings, const std::string& arguments) {
  const std::string command = fmt::format("'{}' {}", settings.self, arguments);
  const auto started = std::chrono::steady_clock::now();
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  if (!pipe) throw std::runtime_error("bench: cannot run " + command);
  std::string text;
  char chunk[4096];
  for (std::size_t n; (n = std::fread(chunk, 1, sizeof chunk, pipe.get())) > 0;) text.append(chunk, n);
  const int status = pclose(pipe.release());
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  if (status != 0) throw std::runtime_error(fmt::format("bench: `{}` failed (status {})", command, status));
  return {nlohmann::json::parse(text), wall_s};
}

}  // namespace

void bench_studies(BenchReport& report, const BenchSettings& settings) {
  const Finished dh = run_json(settings, "dh-extract --noise --json");
  report.add({"dh.refinement_time", dh.output.at("refine_wall_s").get<double>(), "s", kInlineBudget_s,
              "inline budget of a long computation (docs/DESIGN.md §3)", kInlineBudget_s, false});
  if (settings.quick) return;

  const Finished support = run_json(settings, "support-mcs --json");
  const Finished support_one = run_json(settings, "support-mcs --json --threads 1");
  report.add({"study.support_mcs.wall_time", support.wall_s, "s", support_one.wall_s,
              "the same study on one thread", std::nullopt, false});

  const Finished registration = run_json(settings, "register-mcs --json");
  double instrument_s = 0.0;
  for (const auto& set : registration.output.at("sets")) {
    instrument_s += set.at("instrument_time_s_mean").get<double>() * set.at("icp_tests").get<double>();
  }
  report.add({"study.register_mcs.wall_time", registration.wall_s, "s", instrument_s,
              "instrument time of all its registrations (virtual clock)", std::nullopt, false});
}

}  // namespace tachy::lab
