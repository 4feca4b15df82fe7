// SPDX-License-Identifier: Apache-2.0
// tachy-lab bench: the performance figures of docs/results.md ("Performance and footprint") in one run — protocol
// round trips, BVH, beam model, TSP, registration and DH compute, and the wall
// time of the two Monte-Carlo studies — each against its baseline.
#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bench_report.hpp"
#include "lab_command.hpp"

namespace tachy::lab {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

nlohmann::json BenchReport::to_json() const {
  nlohmann::json figures = nlohmann::json::array();
  for (const auto& f : figures_) {
    nlohmann::json j = {{"name", f.name},         {"value", f.value},
                        {"unit", f.unit},         {"baseline", f.baseline},
                        {"baseline_what", f.baseline_what}, {"ratio", f.ratio()}};
    if (f.target) {
      j["target"] = *f.target;
      j["meets_target"] = f.higher_is_better ? f.value >= *f.target : f.value <= *f.target;
    }
    figures.push_back(std::move(j));
  }
  return {{"figures", figures}, {"notes", notes_}};
}

void BenchReport::print() const {
  std::printf("%-44s %14s %-8s %14s %10s  %s\n", "figure", "value", "unit", "baseline", "ratio", "baseline is / target");
  for (const auto& f : figures_) {
    std::string target;
    if (f.target) {
      const bool met = f.higher_is_better ? f.value >= *f.target : f.value <= *f.target;
      target = fmt::format("; target {} {:g} {}", f.higher_is_better ? ">=" : "<=", *f.target, met ? "met" : "NOT met");
    }
    std::printf("%-44s %14.6g %-8s %14.6g %10.4g  %s%s\n", f.name.c_str(), f.value, f.unit.c_str(), f.baseline,
                f.ratio(), f.baseline_what.c_str(), target.c_str());
  }
  for (const auto& [key, value] : notes_.items()) std::printf("note %s: %s\n", key.c_str(), value.dump().c_str());
}

namespace {

std::string first_line_with(const char* path, const std::string& prefix) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(prefix, 0) == 0) return line.substr(line.find(':') + 1);
  }
  return "";
}

nlohmann::json load_average() {
  double load[3] = {0, 0, 0};
  std::ifstream in("/proc/loadavg");
  in >> load[0] >> load[1] >> load[2];
  return {load[0], load[1], load[2]};
}

// The parts of a run, in the order they run; --only picks some of them.
struct BenchPart {
  const char* name;
  void (*run)(BenchReport&, const BenchSettings&);
};
constexpr BenchPart kParts[] = {
    {"protocol", bench_protocol}, {"geometry", bench_geometry},         {"beam", bench_beam},
    {"tsp", bench_tsp},           {"registration", bench_registration}, {"studies", bench_studies},
};

struct Options {
  bool json = false;
  bool quick = false;
  std::vector<std::string> only;  ///< empty: every part
};

int run(const Options& options, const std::string& self) {
  BenchReport report;
  const BenchSettings settings{options.quick, self};
  const auto started = std::chrono::steady_clock::now();
  std::string cpu = first_line_with("/proc/cpuinfo", "model name");
  if (!cpu.empty() && cpu.front() == ' ') cpu.erase(0, 1);
  report.note("cpu", cpu);
  report.note("hardware_threads", std::thread::hardware_concurrency());
  report.note("load_average_start", load_average());
  report.note("mode", options.quick ? "quick" : "full");
  if (!options.only.empty()) report.note("only", options.only);

  for (const BenchPart& part : kParts) {
    if (options.only.empty() || std::find(options.only.begin(), options.only.end(), part.name) != options.only.end()) {
      part.run(report, settings);
    }
  }

  report.note("load_average_end", load_average());
  report.note("wall_s", std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count());
  for (const auto& f : report.figures()) {
    if (!std::isfinite(f.value) || !std::isfinite(f.baseline) || !std::isfinite(f.ratio())) {
      std::fprintf(stderr, "tachy-lab bench: figure %s is not finite\n", f.name.c_str());
      return 1;
    }
  }
  if (options.json) {
    std::printf("%s\n", report.to_json().dump(2).c_str());
  } else {
    report.print();
  }
  return 0;
}

const LabCommandRegistration kBench{LabCommand{
    "bench",
    "performance figures, each against a baseline measured in the same run",
    [](CLI::App& sub) -> LabRun {
      auto options = std::make_shared<Options>();
      sub.add_flag("--json", options->json, "print every figure with value, unit, baseline and ratio as JSON");
      sub.add_flag("--quick", options->quick, "fewer repetitions and no full studies (a smoke test, seconds)");
      std::vector<std::string> names;
      for (const BenchPart& part : kParts) names.emplace_back(part.name);
      sub.add_option("--only", options->only,
                     "run only these parts (comma-separated): protocol, geometry, beam, tsp, registration, "
                     "studies (DH refinement and, unless --quick, the two Monte-Carlo studies)")
          ->delimiter(',')
          ->check(CLI::IsMember(names));
      // The studies run as subprocesses of this very binary.
      return [options] { return run(*options, std::filesystem::read_symlink("/proc/self/exe").string()); };
    }}};

}  // namespace
}  // namespace tachy::lab
