// SPDX-License-Identifier: Apache-2.0
// Crash safety of the journal (docs/DESIGN.md §3: nothing acknowledged is lost).
// The real tachyd binary runs scans on the simulated instrument and is killed
// with SIGKILL at random moments, then restarted on the same journal, over and
// over. Every measurement a client was told about (an event.measurements
// notification, sent only after the record was fsync'ed) must be in the
// journal afterwards, and every restart must succeed whatever the kill tore.
#include <doctest/doctest.h>

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <string>
#include <vector>

#include "tachyd_process.hpp"
#include "tachy/app/journal_file.hpp"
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

}  // namespace

TEST_CASE("SIGKILL during scans never loses a measurement a client was told about") {
  const fs::path dir = fs::temp_directory_path() / ("tachy-crash-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const int cycles = std::getenv("TACHY_CRASH_CYCLES") ? std::atoi(std::getenv("TACHY_CRASH_CYCLES")) : 100;
  std::mt19937 rng(20261212);
  // A 12-point scan takes about 0.3 s at --time-scale 40; kills land anywhere
  // from before the scan starts to after it ended.
  std::uniform_int_distribution<int> kill_after_ms(0, 400);

  std::set<std::uint64_t> told;
  int kills_mid_scan = 0;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    CAPTURE(cycle);
    TachydProcess daemon = start_tachyd(dir, cycle + 1);
    const auto port = daemon.wait_for_port(20s);
    if (!port) FAIL("tachyd did not start:\n" << daemon.log_text());
    auto connected = Client::connect("127.0.0.1", *port, 5s);
    REQUIRE(std::holds_alternative<std::unique_ptr<Client>>(connected));
    auto& client = *std::get<std::unique_ptr<Client>>(connected);
    ok(client.call("events.subscribe", {{"topics", {"measurements"}}}));
    ok(client.call("control.acquire"));
    ok(client.call("scan.circle", {{"radius_rad", 0.05}, {"points", 12}, {"center_hz", 0.3}, {"center_v", 1.5}}));

    const auto kill_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(kill_after_ms(rng));
    int seen_this_cycle = 0;
    while (std::chrono::steady_clock::now() < kill_at) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(kill_at - std::chrono::steady_clock::now());
      auto event = client.next_event(std::max(left, std::chrono::milliseconds(1)));
      if (event && (*event)["method"] == "event.measurements") {
        told.insert((*event)["params"]["id"].get<std::uint64_t>());
        ++seen_this_cycle;
      }
    }
    if (seen_this_cycle > 0 && seen_this_cycle < 12) ++kills_mid_scan;
    daemon.kill_now();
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
