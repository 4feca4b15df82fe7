// SPDX-License-Identifier: Apache-2.0
// Crash safety of the journal (docs/security.md: nothing acknowledged is
// lost). The real tachyd binary runs scans on the simulated instrument and is
// killed with SIGKILL at random moments, then restarted on the same journal,
// over and over. Every measurement a client was told about (an
// event.measurements notification, sent only after the record was fsync'ed)
// must be in the journal afterwards, and every restart must succeed whatever
// the kill tore. The second case also damages one random byte of the journal
// between restarts: every acknowledged record is then either in the journal
// byte for byte or in a line the restarted daemon reports (journal.list's
// `damaged`), and no id is handed out twice.
#include <doctest/doctest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tachyd_process.hpp"
#include "tachy/app/journal_file.hpp"
#include "tachy/core/journal_record.hpp"
#include "tachy/protocol_client/client.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using tachy::protocol_client::Client;
using tachy::testing::TachydProcess;

constexpr const char* kStation = "crash";

/// tachyd on the simulated lab scene, paced so that a scan takes a while.
TachydProcess start_tachyd(const fs::path& journal_dir, int seed) {
  return TachydProcess(TACHY_TACHYD_PATH,
                       {"--listen", "127.0.0.1:0", "--journal", journal_dir.string(), "--station-name", kStation,
                        "--scene", "lab", "--seed", std::to_string(seed), "--time-scale", "40"},
                       journal_dir / "tachyd.log");
}

nlohmann::json ok(const tachy::protocol_client::CallResult& result) {
  REQUIRE(std::holds_alternative<nlohmann::json>(result));
  return std::get<nlohmann::json>(result);
}

/// One cycle: start tachyd, note what the restarted daemon reports as damaged,
/// start a 12-point scan and kill tachyd after kill_after_ms. Returns the ids
/// of the measurements the client was told about.
struct Cycle {
  std::vector<std::uint64_t> told;
  nlohmann::json damaged;  ///< journal.list's report at start-up
};

Cycle run_cycle(const fs::path& dir, int seed, int kill_after_ms) {
  Cycle out;
  TachydProcess daemon = start_tachyd(dir, seed);
  const auto port = daemon.wait_for_port(20s);
  if (!port) FAIL("tachyd did not start:\n" << daemon.log_text());
  auto connected = Client::connect("127.0.0.1", *port, 5s);
  REQUIRE(std::holds_alternative<std::unique_ptr<Client>>(connected));
  auto& client = *std::get<std::unique_ptr<Client>>(connected);
  out.damaged = ok(client.call("journal.list", {{"limit", 1}}))["damaged"];
  ok(client.call("events.subscribe", {{"topics", {"measurements"}}}));
  ok(client.call("control.acquire"));
  ok(client.call("scan.circle", {{"radius_rad", 0.05}, {"points", 12}, {"center_hz", 0.3}, {"center_v", 1.5}}));
  const auto kill_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(kill_after_ms);
  while (std::chrono::steady_clock::now() < kill_at) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(kill_at - std::chrono::steady_clock::now());
    auto event = client.next_event(std::max(left, std::chrono::milliseconds(1)));
    if (event && (*event)["method"] == "event.measurements") out.told.push_back((*event)["params"]["id"].get<std::uint64_t>());
  }
  daemon.kill_now();
  return out;
}

int cycles_from(const char* variable, int fallback) {
  return std::getenv(variable) ? std::atoi(std::getenv(variable)) : fallback;
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Each complete record line of a journal's bytes: id → (offset, the line with its '\n').
std::map<std::uint64_t, std::pair<std::size_t, std::string>> record_lines(const std::string& text) {
  std::map<std::uint64_t, std::pair<std::size_t, std::string>> out;
  for (std::size_t at = 0; at < text.size();) {
    const auto end = text.find('\n', at);
    if (end == std::string::npos) break;
    std::string line = text.substr(at, end + 1 - at);
    const auto scan = tachy::core::parse_journal(line);
    if (scan.records.size() == 1) out.emplace(scan.records[0].id, std::make_pair(at, std::move(line)));
    at = end + 1;
  }
  return out;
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
    const Cycle result = run_cycle(dir, cycle + 1, kill_after_ms(rng));
    told.insert(result.told.begin(), result.told.end());
    if (!result.told.empty() && result.told.size() < 12) ++kills_mid_scan;
  }

  // The restart after the last kill must also come up cleanly.
  {
    TachydProcess daemon = start_tachyd(dir, 999);
    REQUIRE(daemon.wait_for_port(20s).has_value());
    daemon.kill_now();
  }
  auto journal = tachy::app::JournalFile::open(dir, kStation);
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

TEST_CASE("SIGKILL and a damaged byte between restarts: every acknowledged record intact or reported") {
  const fs::path dir = fs::temp_directory_path() / ("tachy-damage-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path path = dir / (std::string(kStation) + ".jsonl");
  const int cycles = cycles_from("TACHY_DAMAGE_CYCLES", 30);
  std::mt19937 rng(20261224);
  std::uniform_int_distribution<int> kill_after_ms(0, 400);
  std::uniform_int_distribution<int> flip(1, 255);

  std::map<std::uint64_t, std::string> acknowledged;  // id → its line as first journalled
  std::set<std::uint64_t> reported;                   // ids in a line some restart reported
  int told_twice = 0;
  int damage_unreported = 0;
  int damages = 0;
  std::optional<std::size_t> damaged_at;  // the byte damaged before this restart
  std::string before;                     // the journal's bytes then (before the damage)
  for (int cycle = 0; cycle <= cycles; ++cycle) {
    CAPTURE(cycle);
    const Cycle result = run_cycle(dir, cycle + 1, cycle == cycles ? 0 : kill_after_ms(rng));
    // What the restart reported covers the damaged byte, and names the records there.
    const auto lines = record_lines(before);
    for (const auto& d : result.damaged) {
      const auto from = d["byte_offset"].get<std::size_t>();
      const auto to = from + d["bytes"].get<std::size_t>();
      for (const auto& [id, line] : lines) {
        if (line.first < to && line.first + line.second.size() > from) reported.insert(id);
      }
    }
    if (damaged_at) {
      bool covered = false;
      for (const auto& d : result.damaged) {
        const auto from = d["byte_offset"].get<std::size_t>();
        covered = covered || (*damaged_at >= from && *damaged_at < from + d["bytes"].get<std::size_t>());
      }
      if (!covered) {
        ++damage_unreported;
        MESSAGE("damage at byte " << *damaged_at << " not reported: " << result.damaged.dump());
      }
    }
    // The kill left the journal as it is now: note each new acknowledged line.
    const std::string after_kill = read_all(path);
    const auto now = record_lines(after_kill);
    for (const auto id : result.told) {
      if (acknowledged.count(id) != 0) ++told_twice;
      const auto it = now.find(id);
      acknowledged[id] = it == now.end() ? std::string() : it->second.second;  // empty: lost at once
    }
    damaged_at.reset();
    before = after_kill;
    if (cycle < cycles && !after_kill.empty()) {
      // One random byte changed, as a failing medium might.
      std::string damaged = after_kill;
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, damaged.size() - 1)(rng);
      damaged[at] = static_cast<char>(damaged[at] ^ flip(rng));
      std::ofstream(path, std::ios::binary | std::ios::trunc) << damaged;
      damaged_at = at;
      ++damages;
    }
  }
  // Every acknowledged record is in the final journal byte for byte, or was reported.
  const auto final_lines = record_lines(read_all(path));
  int intact = 0;
  int lost = 0;
  for (const auto& [id, line] : acknowledged) {
    const auto it = final_lines.find(id);
    if (!line.empty() && it != final_lines.end() && it->second.second == line) {
      ++intact;
    } else if (reported.count(id) == 0) {
      ++lost;
      MESSAGE("record " << id << " lost unreported");
    }
  }
  MESSAGE(cycles << " kills, " << damages << " damaged bytes, " << acknowledged.size() << " records acknowledged, "
                 << intact << " intact, " << reported.size() << " in reported lines, " << lost
                 << " lost unreported, " << damage_unreported << " damages unreported, " << told_twice
                 << " ids told twice");
  CHECK(lost == 0);
  CHECK(damage_unreported == 0);
  CHECK(told_twice == 0);
  CHECK(acknowledged.size() > static_cast<std::size_t>(cycles));
  fs::remove_all(dir);
}
