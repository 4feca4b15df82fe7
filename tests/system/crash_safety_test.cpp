// SPDX-License-Identifier: Apache-2.0
// Crash safety of the journal (docs/DESIGN.md §3: nothing acknowledged is
// lost). The real tachyd binary runs scans on the simulated instrument and is
// killed with SIGKILL at random moments, then restarted on the same journal,
// over and over. Every measurement a client was told about (an
// event.measurements notification, sent only after the record was fsync'ed)
// must be in the journal afterwards, and every restart must succeed whatever
// the kill tore. The second case is the crash-and-damage soak of
// host_tools/child_process/journal_soak.hpp, short (`tachy-lab journal-soak`
// runs it long): one random byte of the journal changed between restarts,
// every damage reported, no acknowledged record lost unreported.
#include <doctest/doctest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tachy/app/journal_file.hpp"
#include "tachy/child_process/journal_soak.hpp"

namespace {

namespace fs = std::filesystem;
namespace cp = tachy::child_process;

int cycles_from(const char* variable, int fallback) {
  return std::getenv(variable) ? std::atoi(std::getenv(variable)) : fallback;
}

}  // namespace

TEST_CASE("SIGKILL during scans never loses a measurement a client was told about") {
  const fs::path dir = fs::temp_directory_path() / ("tachy-crash-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int cycles = cycles_from("TACHY_CRASH_CYCLES", 100);
  std::mt19937 rng(20261212);
  // A 12-point scan takes about 0.3 s at --time-scale 40; kills land anywhere
  // from before the scan starts to after it ended.
  std::uniform_int_distribution<int> kill_after_ms(0, 400);

  std::set<std::uint64_t> told;
  int kills_mid_scan = 0;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    CAPTURE(cycle);
    const cp::KillCycle result = cp::run_kill_cycle(TACHY_TACHYD_PATH, dir, cycle + 1, kill_after_ms(rng));
    told.insert(result.told.begin(), result.told.end());
    if (!result.told.empty() && result.told.size() < 12) ++kills_mid_scan;
  }
  // The restart after the last kill must also come up cleanly.
  const cp::KillCycle last = cp::run_kill_cycle(TACHY_TACHYD_PATH, dir, 999, 0);
  told.insert(last.told.begin(), last.told.end());

  auto journal = tachy::app::JournalFile::open(dir, "crash");
  REQUIRE(std::holds_alternative<tachy::app::JournalFile>(journal));
  std::set<std::uint64_t> journalled;
  for (const auto& record : std::get<tachy::app::JournalFile>(journal).records()) journalled.insert(record.id);

  std::vector<std::uint64_t> lost;
  for (const auto id : told) {
    if (!journalled.count(id)) lost.push_back(id);
  }
  MESSAGE(cycles << " kills, " << kills_mid_scan << " in the middle of a scan, " << told.size()
                 << " measurements told, " << journalled.size() << " journalled");
  CHECK(lost.empty());
  CHECK(told.size() > static_cast<std::size_t>(cycles));  // the kills did not all land before the first shot
  CHECK(kills_mid_scan > cycles / 4);
  fs::remove_all(dir);
}

TEST_CASE("SIGKILL and a damaged byte between restarts: every damage reported, nothing lost unreported") {
  cp::JournalSoakOptions options;
  options.tachyd = TACHY_TACHYD_PATH;
  options.work_dir = fs::temp_directory_path() / ("tachy-damage-" + std::to_string(getpid()));
  options.cycles = cycles_from("TACHY_DAMAGE_CYCLES", 30);
  const cp::JournalSoakReport report = cp::run_journal_soak(options);
  for (const auto& problem : report.problems) MESSAGE(problem);
  MESSAGE(report.cycles << " kills, " << report.damaged_bytes << " damaged bytes, " << report.acknowledged
                        << " records acknowledged, " << report.intact << " intact, " << report.in_reported_lines
                        << " in reported lines, " << report.lost_unreported << " lost unreported, "
                        << report.damage_unreported << " damages unreported, " << report.told_twice
                        << " ids told twice");
  CHECK(report.lost_unreported == 0);
  CHECK(report.damage_unreported == 0);
  CHECK(report.told_twice == 0);
  CHECK(report.acknowledged > static_cast<std::size_t>(report.cycles));
  fs::remove_all(options.work_dir);
}
