// SPDX-License-Identifier: Apache-2.0
// tachy-lab journal-soak: the journal's crash-and-damage soak, long
// (host_tools/child_process/journal_soak.hpp; ctest runs 30 cycles of it in
// tests/system/crash_safety_test.cpp). Prints the counts and PASS or FAIL.
#include <fmt/format.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>

#include "lab_command.hpp"
#include "tachy/child_process/journal_soak.hpp"

namespace tachy::lab {
namespace {

namespace fs = std::filesystem;

struct Options {
  int cycles = 200;
  std::uint32_t seed = 20261224;
  std::string tachyd;    ///< empty: beside tachy-lab
  std::string work_dir;  ///< empty: a temporary one, removed on PASS
};

int run(const Options& o) {
  child_process::JournalSoakOptions options;
  options.tachyd = o.tachyd.empty() ? fs::read_symlink("/proc/self/exe").parent_path() / "tachyd" : fs::path(o.tachyd);
  options.work_dir = o.work_dir.empty() ? fs::temp_directory_path() / fmt::format("tachy-journal-soak-{}", getpid())
                                        : fs::path(o.work_dir);
  options.cycles = o.cycles;
  options.seed = o.seed;
  if (!fs::exists(options.tachyd)) {
    fmt::print(stderr, "tachy-lab journal-soak: no tachyd at {} (use --tachyd)\n", options.tachyd.string());
    return 2;
  }
  try {
    const auto r = child_process::run_journal_soak(options);
    for (const auto& problem : r.problems) fmt::print("  {}\n", problem);
    fmt::print("journal-soak: {} kills, {} damaged bytes, {} records acknowledged: {} intact, {} in reported lines, "
               "{} lost unreported; {} damages unreported, {} ids told twice\n",
               r.cycles, r.damaged_bytes, r.acknowledged, r.intact, r.in_reported_lines, r.lost_unreported,
               r.damage_unreported, r.told_twice);
    fmt::print("journal-soak: {}\n", r.passed() ? "PASS" : "FAIL");
    if (r.passed() && o.work_dir.empty()) fs::remove_all(options.work_dir);
    return r.passed() ? 0 : 1;
  } catch (const std::exception& error) {
    fmt::print(stderr, "tachy-lab journal-soak: {}\n", error.what());
    return 1;
  }
}

const LabCommandRegistration kRegistration{LabCommand{
    "journal-soak",
    "journal crash-and-damage soak: SIGKILL tachyd at random points, one damaged byte between restarts",
    [](CLI::App& sub) -> LabRun {
      auto o = std::make_shared<Options>();
      sub.add_option("--cycles", o->cycles, "kill-restart cycles, each with one damaged byte")
          ->check(CLI::Range(1, 100000))
          ->capture_default_str();
      sub.add_option("--seed", o->seed, "seed of the kill times and the damage")->capture_default_str();
      sub.add_option("--tachyd", o->tachyd, "tachyd binary (default: beside tachy-lab)");
      sub.add_option("--work-dir", o->work_dir, "journal and log (default: a temporary one, removed on PASS)");
      return [o] { return run(*o); };
    }}};

}  // namespace
}  // namespace tachy::lab
