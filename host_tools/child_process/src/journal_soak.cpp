// SPDX-License-Identifier: Apache-2.0
#include "tachy/child_process/journal_soak.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <stdexcept>

#include "tachy/child_process/child_process.hpp"
#include "tachy/core/journal_record.hpp"
#include "tachy/protocol_client/client.hpp"

namespace tachy::child_process {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using protocol_client::Client;

constexpr const char* kStation = "crash";

nlohmann::json must(const protocol_client::CallResult& result, const char* what) {
  if (const auto* value = std::get_if<nlohmann::json>(&result)) return *value;
  throw std::runtime_error(fmt::format("{} failed", what));
}

std::string read_all(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_all(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

/// Each complete record line: id → (offset, the line with its '\n').
std::map<std::uint64_t, std::pair<std::size_t, std::string>> record_lines(const std::string& text) {
  std::map<std::uint64_t, std::pair<std::size_t, std::string>> out;
  for (std::size_t at = 0; at < text.size();) {
    const auto end = text.find('\n', at);
    if (end == std::string::npos) break;
    std::string line = text.substr(at, end + 1 - at);
    const auto scan = core::parse_journal(line);
    if (scan.records.size() == 1) out.emplace(scan.records[0].id, std::make_pair(at, std::move(line)));
    at = end + 1;
  }
  return out;
}

bool covers(const nlohmann::json& diagnostic, std::size_t from, std::size_t to) {
  const auto start = diagnostic["byte_offset"].get<std::size_t>();
  return from < start + diagnostic["bytes"].get<std::size_t>() && to > start;
}

}  // namespace

fs::path soak_journal_path(const fs::path& journal_dir) { return journal_dir / (std::string(kStation) + ".jsonl"); }

KillCycle run_kill_cycle(const fs::path& tachyd, const fs::path& journal_dir, int seed, int kill_after_ms) {
  ChildProcess daemon(tachyd.string(),
                      {"--listen", "127.0.0.1:0", "--journal", journal_dir.string(), "--station-name", kStation,
                       "--scene", "lab", "--seed", std::to_string(seed), "--time-scale", "40"},
                      journal_dir / "tachyd.log");
  const auto port = wait_for_tachyd_port(daemon, 20s);
  if (!port) throw std::runtime_error("tachyd did not start:\n" + daemon.log_text());
  auto connected = Client::connect("127.0.0.1", *port, 5s);
  if (!std::holds_alternative<std::unique_ptr<Client>>(connected)) throw std::runtime_error("cannot connect to tachyd");
  auto& client = *std::get<std::unique_ptr<Client>>(connected);
  KillCycle out;
  out.damaged = must(client.call("journal.list", {{"limit", 1}}), "journal.list")["damaged"];
  must(client.call("events.subscribe", {{"topics", {"measurements"}}}), "events.subscribe");
  must(client.call("control.acquire"), "control.acquire");
  must(client.call("scan.circle", {{"radius_rad", 0.05}, {"points", 12}, {"center_hz", 0.3}, {"center_v", 1.5}}),
       "scan.circle");
  const auto kill_at = std::chrono::steady_clock::now() + std::chrono::milliseconds(kill_after_ms);
  while (std::chrono::steady_clock::now() < kill_at) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(kill_at - std::chrono::steady_clock::now());
    auto event = client.next_event(std::max(left, std::chrono::milliseconds(1)));
    if (event && (*event)["method"] == "event.measurements") out.told.push_back((*event)["params"]["id"].get<std::uint64_t>());
  }
  daemon.kill();
  return out;
}

JournalSoakReport run_journal_soak(const JournalSoakOptions& options) {
  fs::remove_all(options.work_dir);
  fs::create_directories(options.work_dir);
  const fs::path path = soak_journal_path(options.work_dir);
  std::mt19937 rng(options.seed);
  // A 12-point scan takes about 0.3 s at --time-scale 40.
  std::uniform_int_distribution<int> kill_after_ms(0, 400);
  std::uniform_int_distribution<int> flip(1, 255);

  JournalSoakReport report;
  report.cycles = options.cycles;
  std::map<std::uint64_t, std::string> acknowledged;  // id → its line as first journalled
  std::set<std::uint64_t> reported;
  std::optional<std::size_t> damaged_at;  // the byte damaged before this restart
  char damaged_from = 0;                  // its value before
  std::string before;                     // the journal's bytes then, undamaged
  for (int cycle = 0; cycle <= options.cycles; ++cycle) {
    // The last cycle only checks the last damage.
    const KillCycle result = run_kill_cycle(options.tachyd, options.work_dir, cycle + 1,
                                            cycle == options.cycles ? 0 : kill_after_ms(rng));
    for (const auto& [id, line] : record_lines(before)) {
      for (const auto& d : result.damaged) {
        if (covers(d, line.first, line.first + line.second.size())) reported.insert(id);
      }
    }
    if (damaged_at) {
      const bool covered = std::any_of(result.damaged.begin(), result.damaged.end(),
                                       [&](const nlohmann::json& d) { return covers(d, *damaged_at, *damaged_at + 1); });
      if (!covered) {
        ++report.damage_unreported;
        report.problems.push_back(fmt::format("cycle {}: the damaged byte {} was not reported", cycle, *damaged_at));
      }
      // Undone where the file still holds it (a damaged torn tail was cut off).
      std::string bytes = read_all(path);
      if (*damaged_at < bytes.size() && bytes.compare(0, *damaged_at, before, 0, *damaged_at) == 0) {
        bytes[*damaged_at] = damaged_from;
        write_all(path, bytes);
      }
      damaged_at.reset();
    }
    const std::string after_kill = read_all(path);
    const auto lines = record_lines(after_kill);
    for (const auto id : result.told) {
      if (acknowledged.count(id) != 0) {
        ++report.told_twice;
        report.problems.push_back(fmt::format("cycle {}: id {} was told twice", cycle, id));
      }
      const auto it = lines.find(id);
      acknowledged[id] = it == lines.end() ? std::string() : it->second.second;  // empty: not journalled at all
    }
    before = after_kill;
    if (cycle < options.cycles && !after_kill.empty()) {
      std::string damaged = after_kill;
      const std::size_t at = std::uniform_int_distribution<std::size_t>(0, damaged.size() - 1)(rng);
      damaged_from = damaged[at];
      damaged[at] = static_cast<char>(damaged[at] ^ flip(rng));
      write_all(path, damaged);
      damaged_at = at;
      ++report.damaged_bytes;
    }
  }
  const auto final_lines = record_lines(read_all(path));
  for (const auto& [id, line] : acknowledged) {
    const auto it = final_lines.find(id);
    if (!line.empty() && it != final_lines.end() && it->second.second == line) {
      ++report.intact;
    } else if (reported.count(id) == 0) {
      ++report.lost_unreported;
      report.problems.push_back(fmt::format("record {} is neither intact nor in a reported line", id));
    }
  }
  report.acknowledged = acknowledged.size();
  report.in_reported_lines = reported.size();
  return report;
}

}  // namespace tachy::child_process
