// SPDX-License-Identifier: Apache-2.0
// The journal's crash-and-damage soak with the real tachyd: start it on a
// journal, start a 12-point scan, SIGKILL it at a random moment, and between
// restarts change one random byte of the journal. Each restart must report
// the line that byte lies in (journal.list's `damaged`); no measurement id may
// be told twice; every measurement a client was told about must be in the
// journal byte for byte at the end, or in a line a restart reported. Each
// damage is undone once its restart was checked, so that the next one is
// checked on its own (a journal damaged in more than 100 lines lists 100 and
// counts the rest). Used by tests/system/crash_safety_test.cpp (short) and
// `tachy-lab journal-soak` (≥ 200 cycles).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace tachy::child_process {

struct KillCycle {
  std::vector<std::uint64_t> told;  ///< ids of event.measurements the client got
  nlohmann::json damaged;           ///< journal.list's `damaged` at start-up
};

/// One cycle on `journal_dir` (station "crash"): tachyd --scene lab
/// --time-scale 40 with `seed`, killed `kill_after_ms` after the scan
/// started. Throws std::runtime_error when tachyd does not come up.
KillCycle run_kill_cycle(const std::filesystem::path& tachyd, const std::filesystem::path& journal_dir, int seed,
                         int kill_after_ms);

/// The journal file run_kill_cycle uses in `journal_dir`.
std::filesystem::path soak_journal_path(const std::filesystem::path& journal_dir);

struct JournalSoakOptions {
  std::filesystem::path tachyd;
  std::filesystem::path work_dir;  ///< emptied, then holds the journal
  int cycles = 200;
  std::uint32_t seed = 20261224;
};

struct JournalSoakReport {
  int cycles = 0;
  int damaged_bytes = 0;
  std::size_t acknowledged = 0;      ///< measurements a client was told about
  std::size_t intact = 0;            ///< of them, byte for byte in the final journal
  std::size_t in_reported_lines = 0; ///< ids in a line some restart reported
  std::size_t lost_unreported = 0;   ///< neither: the failure the soak looks for
  int damage_unreported = 0;         ///< restarts that did not report the damaged byte
  int told_twice = 0;                ///< ids handed out again
  std::vector<std::string> problems; ///< what went wrong, for people
  bool passed() const {
    return lost_unreported == 0 && damage_unreported == 0 && told_twice == 0 &&
           acknowledged > static_cast<std::size_t>(cycles);
  }
};

JournalSoakReport run_journal_soak(const JournalSoakOptions& options);

}  // namespace tachy::child_process
