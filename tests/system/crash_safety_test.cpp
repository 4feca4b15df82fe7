// SPDX-License-Identifier: Apache-2.0
// Crash safety of the journal (DESIGN.md §4: nothing acknowledged is lost).
// The real tachyd binary runs scans on the simulated instrument and is killed
// with SIGKILL at random moments, then restarted on the same journal, over and
// over. Every measurement a client was told about (an event.measurements
// notification, sent only after the record was fsync'ed) must be in the
// journal afterwards, and every restart must succeed whatever the kill tore.
#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "tachy/app/journal_file.hpp"
#include "tachy/protocol_client/client.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using tachy::protocol_client::Client;

constexpr const char* kStation = "crash";

/// One tachyd process with its log in a file (a pipe would need draining).
class TachydProcess {
 public:
  TachydProcess(const fs::path& journal_dir, int seed) : log_(journal_dir / "tachyd.log") {
    fs::remove(log_);  // so that the previous run's "listening" line cannot be read
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      const std::string seed_text = std::to_string(seed);
      execl(TACHY_TACHYD_PATH, TACHY_TACHYD_PATH, "--listen", "127.0.0.1:0", "--journal", journal_dir.c_str(),
            "--station-name", kStation, "--scene", "lab", "--seed", seed_text.c_str(), "--time-scale", "40",
            static_cast<char*>(nullptr));
      _exit(127);
    }
  }
  ~TachydProcess() { kill_now(); }
  TachydProcess(const TachydProcess&) = delete;
  TachydProcess& operator=(const TachydProcess&) = delete;

  /// The port from the "listening on 127.0.0.1:PORT" log line.
  std::optional<std::uint16_t> wait_for_port(std::chrono::seconds timeout) const {
    static const std::regex listening{R"(listening on 127\.0\.0\.1:(\d+))"};
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(log_);
      std::string line;
      while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, listening)) return static_cast<std::uint16_t>(std::stoi(m[1]));
      }
      if (exited()) return std::nullopt;
      std::this_thread::sleep_for(10ms);
    }
    return std::nullopt;
  }

  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  std::string log_text() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  bool exited() const {
    int status = 0;
    return waitpid(pid_, &status, WNOHANG) == pid_;
  }

  fs::path log_;
  pid_t pid_ = -1;
};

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
    TachydProcess daemon(dir, cycle + 1);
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
    TachydProcess daemon(dir, 999);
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
