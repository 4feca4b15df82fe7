// SPDX-License-Identifier: Apache-2.0
// Happy paths and documented edges of methods over TCP: instrument.laser,
// face II angles, job.list, events.unsubscribe, journal.export (JSON, CSV,
// paging, a journal far larger than a connection's output queue).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <thread>

#include "daemon_fixture.hpp"
#include "tachy/core/journal_record.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;

namespace {

protocol_client::CallError expect_error(const protocol_client::CallResult& r) {
  REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
  return std::get<protocol_client::CallError>(r);
}

nlohmann::json wait_for_job(protocol_client::Client& client, std::uint64_t job_id) {
  nlohmann::json status;
  for (int i = 0; i < 3000; ++i) {
    status = expect_ok(client.call("job.status", {{"job_id", job_id}}));
    const auto state = status["state"].get<std::string>();
    if (state != "queued" && state != "running") break;
    std::this_thread::sleep_for(5ms);
  }
  return status;
}

/// n shots in one scan.points job; returns once they are journalled.
void measure_n(protocol_client::Client& client, int n) {
  nlohmann::json targets = nlohmann::json::array();
  for (int i = 0; i < n; ++i) targets.push_back({{"hz", 0.3 + 0.002 * i}, {"v", 1.5}});
  const auto job = expect_ok(client.call("scan.points", {{"targets", targets}}));
  REQUIRE(wait_for_job(client, job["job_id"].get<std::uint64_t>())["state"] == "done");
}

}  // namespace

TEST_CASE("instrument.laser switches the pointer on and off") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  CHECK(expect_ok(client->call("instrument.laser", {{"on", true}}))["on"] == true);
  CHECK(expect_ok(client->call("sim.truth"))["laser_on"] == true);
  CHECK(expect_ok(client->call("instrument.laser", {{"on", false}}))["on"] == false);
  CHECK(expect_ok(client->call("sim.truth"))["laser_on"] == false);
  const auto wrong = expect_error(client->call("instrument.laser", {{"on", "yes"}}));
  CHECK(wrong.code == -32602);
  CHECK(wrong.message.find("params.on") != std::string::npos);
  CHECK(error_code_of(client->call("instrument.laser")) == "invalid_params");
}

TEST_CASE("instrument.move takes face II, refuses a zenith angle off the circle naming params.v") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto before = expect_ok(client->call("instrument.angles"));
  for (const double v : {6.3, 7.0, -0.1}) {
    CAPTURE(v);
    const auto error = expect_error(client->call("instrument.move", {{"hz", 1.0}, {"v", v}}));
    CHECK(error.code == -32602);
    REQUIRE(error.data["errors"].size() == 1);
    CHECK(error.data["errors"][0]["field"] == "params.v");
  }
  // Nothing moved.
  const auto after = expect_ok(client->call("instrument.angles"));
  // Hz wraps at 2π, and encoder noise near 0 may read just below 2π.
  const double hz_change = std::remainder(after["hz"].get<double>() - before["hz"].get<double>(), 2 * 3.141592653589793);
  CHECK(std::abs(hz_change) < 1e-4);
  // Face II is aimed in face II, not turned into its face I twin.
  const auto moved = expect_ok(client->call("instrument.move", {{"hz", 1.0}, {"v", 4.5}}));
  CHECK(moved["v"].get<double>() == doctest::Approx(4.5).epsilon(1e-4));
  // Scans take face I only.
  CHECK(error_code_of(client->call("scan.points", {{"targets", {{{"hz", 1.0}, {"v", 4.5}}}}})) == "invalid_params");
  CHECK(error_code_of(client->call("scan.circle", {{"radius_rad", 0.05}, {"points", 4}, {"center_v", 4.5}})) ==
        "invalid_params");
}

TEST_CASE("job.list lists every job oldest first with its state") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  CHECK(expect_ok(client->call("job.list"))["jobs"].empty());
  expect_ok(client->call("control.acquire"));
  const auto first = expect_ok(client->call("scan.points", {{"targets", {{{"hz", 0.3}, {"v", 1.5}}}}}));
  const auto second = expect_ok(client->call("scan.circle", {{"radius_rad", 0.02}, {"points", 3}}));
  wait_for_job(*client, second["job_id"].get<std::uint64_t>());
  const auto jobs = expect_ok(client->call("job.list"))["jobs"];
  REQUIRE(jobs.size() == 2);
  CHECK(jobs[0]["job_id"] == first["job_id"]);
  CHECK(jobs[0]["kind"] == "scan.points");
  CHECK(jobs[0]["state"] == "done");
  CHECK(jobs[1]["job_id"] == second["job_id"]);
  CHECK(jobs[1]["kind"] == "scan.circle");
  CHECK(jobs[1]["total"] == 3);
  CHECK(error_code_of(client->call("job.list", {{"all", true}})) == "invalid_params");
}

TEST_CASE("events.unsubscribe stops a topic and reports what remains") {
  DaemonFixture daemon;
  auto watcher = daemon.connect();
  auto actor = daemon.connect();
  const auto subscribed = expect_ok(watcher->call("events.subscribe", {{"topics", {"measurements", "state"}}}));
  CHECK(subscribed["topics"] == nlohmann::json({"measurements", "state"}));
  const auto left = expect_ok(watcher->call("events.unsubscribe", {{"topics", {"measurements"}}}));
  CHECK(left["topics"] == nlohmann::json({"state"}));
  CHECK(left["dropped"] == 0);
  expect_ok(actor->call("control.acquire"));
  const auto shot = expect_ok(actor->call("instrument.measure"));
  // Only state events arrive: measuring, then idle.
  for (int i = 0; i < 2; ++i) {
    const auto event = watcher->next_event(5s);
    REQUIRE(event.has_value());
    CHECK((*event)["method"] == "event.state");
  }
  const auto none = expect_ok(watcher->call("events.unsubscribe", {{"topics", {"state"}}}));
  CHECK(none["topics"].empty());
  expect_ok(actor->call("instrument.measure"));
  CHECK_FALSE(watcher->next_event(200ms).has_value());
  CHECK(error_code_of(watcher->call("events.unsubscribe", {{"topics", {"angels"}}})) == "invalid_params");
  CHECK(error_code_of(watcher->call("events.unsubscribe")) == "invalid_params");
  (void)shot;
}

TEST_CASE("journal.export json holds the records of journal.list") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  measure_n(*client, 3);
  const auto exported = expect_ok(client->call("journal.export", {{"format", "json"}}));
  CHECK(exported["format"] == "json");
  CHECK(exported["records"] == 3);
  CHECK(exported["first_id"] == 1);
  CHECK(exported["next_from_id"].is_null());
  const auto records = nlohmann::json::parse(exported["data"].get<std::string>());
  const auto listed = expect_ok(client->call("journal.list"))["records"];
  REQUIRE(records.size() == 3);
  for (std::size_t i = 0; i < 3; ++i) {
    CHECK(records[i]["id"] == listed[i]["id"]);
    CHECK(records[i]["distance_m"] == listed[i]["distance_m"]);
    CHECK(records[i]["job_kind"] == "scan.points");
  }
}

TEST_CASE("journal.export pages with from_id and limit") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  measure_n(*client, 25);
  std::vector<std::uint64_t> ids;
  nlohmann::json from = 1;
  int pages = 0;
  while (!from.is_null()) {
    const auto page = expect_ok(client->call("journal.export", {{"format", "csv"}, {"from_id", from}, {"limit", 10}}));
    ++pages;
    CHECK(page["total"] == 25);
    const std::string data = page["data"].get<std::string>();
    // Every page is a complete CSV document: header, then its rows.
    CHECK(data.rfind("id,x_e,y_n,z_h,", 0) == 0);
    CHECK(std::count(data.begin(), data.end(), '\n') == page["records"].get<int>() + 1);
    for (std::size_t at = data.find("\r\n") + 2; at < data.size(); at = data.find("\r\n", at) + 2) {
      ids.push_back(std::stoull(data.substr(at, data.find(',', at) - at)));
    }
    from = page["next_from_id"];
  }
  CHECK(pages == 3);
  REQUIRE(ids.size() == 25);
  for (std::size_t i = 0; i < ids.size(); ++i) CHECK(ids[i] == i + 1);
  // Past the newest record: an empty page.
  const auto empty = expect_ok(client->call("journal.export", {{"format", "json"}, {"from_id", 1000}}));
  CHECK(empty["records"] == 0);
  CHECK(empty["data"] == "[]");
  CHECK(empty["first_id"].is_null());
  CHECK(empty["next_from_id"].is_null());
  // Limits are checked and named.
  const auto zero = expect_error(client->call("journal.export", {{"format", "csv"}, {"limit", 0}}));
  CHECK(zero.data["errors"][0]["field"] == "params.limit");
  CHECK(error_code_of(client->call("journal.export", {{"format", "csv"}, {"limit", 10001}})) == "invalid_params");
  CHECK(error_code_of(client->call("journal.export", {{"format", "csv"}, {"from_id", 0}})) == "invalid_params");
  CHECK(error_code_of(client->call("journal.export", {{"format", "xml"}})) == "invalid_params");
}

TEST_CASE("a journal far larger than the output queue is exported page by page on one connection") {
  // 16 000 records written before the daemon starts: about 5 MB as JSON,
  // more than the 4 MiB a connection may have queued.
  const auto dir = std::filesystem::temp_directory_path() / ("tachy-big-journal-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  {
    std::ofstream out(dir / "station.jsonl", std::ios::binary);
    for (std::uint64_t id = 1; id <= 16000; ++id) {
      core::JournalRecord r;
      r.id = id;
      r.time_utc = "2026-12-12T15:01:28.123Z";
      r.instrument_time_s = static_cast<double>(id);
      r.station = "station";
      r.hz_rad = 0.5 + 1e-6 * static_cast<double>(id);
      r.v_rad = 1.4;
      r.distance_m = 4.65348;
      r.p_instrument = Eigen::Vector3d(2.19851, 4.02443, 0.790832);
      r.job_id = 1;
      r.job_kind = "scan.grid";
      r.quality_flags = {"weak_signal"};
      REQUIRE(core::check_journal_record(r) == std::nullopt);
      out << core::to_json_line(r);
    }
  }
  app::DaemonOptions options;
  options.journal_dir = dir.string();
  {
    DaemonFixture daemon(options);
    auto client = daemon.connect();
    std::size_t records = 0;
    std::size_t bytes = 0;
    int pages = 0;
    nlohmann::json from = 1;
    std::uint64_t last_id = 0;
    while (!from.is_null()) {
      const auto page = expect_ok(client->call("journal.export", {{"format", "json"}, {"from_id", from}}));
      ++pages;
      const auto data = nlohmann::json::parse(page["data"].get<std::string>());
      REQUIRE(data.size() == page["records"].get<std::size_t>());
      REQUIRE_FALSE(data.empty());
      CHECK(data.front()["id"].get<std::uint64_t>() == last_id + 1);
      last_id = data.back()["id"].get<std::uint64_t>();
      records += data.size();
      bytes += page["data"].get<std::string>().size();
      from = page["next_from_id"];
    }
    CHECK(records == 16000);
    CHECK(last_id == 16000);
    CHECK(bytes > 4u * 1024 * 1024);
    CHECK(pages > 1);
    // The connection is still there.
    CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

TEST_CASE("journal.list and journal.export flag the damaged records the daemon skipped") {
  const auto dir = std::filesystem::temp_directory_path() / ("tachy-damaged-journal-" + std::to_string(std::random_device{}()));
  std::filesystem::create_directories(dir);
  std::string text;
  for (std::uint64_t id = 1; id <= 20; ++id) {
    core::JournalRecord r;
    r.id = id;
    r.time_utc = "2026-12-12T15:01:28.123Z";
    r.station = "station";
    r.distance_m = 4.0 + static_cast<double>(id);
    text += core::to_json_line(r);
  }
  const auto at = text.find("\"id\":5,");
  REQUIRE(at != std::string::npos);
  text.replace(at, 7, "\"id\":50005,");
  {
    std::ofstream out(dir / "station.jsonl", std::ios::binary);
    out << text;
  }
  app::DaemonOptions options;
  options.journal_dir = dir.string();
  {
    DaemonFixture daemon(options);
    auto client = daemon.connect();
    const auto listed = expect_ok(client->call("journal.list"));
    CHECK(listed["records"].size() == 19);
    REQUIRE(listed["damaged"].size() == 1);
    CHECK(listed["damaged"][0]["issue"] == "damaged");
    CHECK(listed["damaged"][0]["line"] == 5);
    CHECK(listed["damaged"][0]["byte_offset"].get<std::size_t>() == text.rfind('\n', at) + 1);
    CHECK(listed["damaged_not_listed"] == 0);
    const auto exported = expect_ok(client->call("journal.export", {{"format", "csv"}}));
    CHECK(exported["records"] == 19);
    CHECK(exported["damaged"] == listed["damaged"]);
    // New measurements continue after id 20, not after the damaged 50005.
    expect_ok(client->call("control.acquire"));
    measure_n(*client, 1);
    CHECK(expect_ok(client->call("journal.list", {{"offset", 19}}))["records"][0]["id"] == 21);
  }
  std::error_code ignored;
  std::filesystem::remove_all(dir, ignored);
}

TEST_CASE("every method system.methods lists is in PROTOCOL.md's method table with its control and immediacy") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  std::ifstream in(std::string(TACHY_TEST_DATA_DIR) + "/../../PROTOCOL.md");
  REQUIRE(in);
  const std::string protocol((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto methods = expect_ok(client->call("system.methods"))["methods"];
  REQUIRE(methods.size() > 30);
  for (const auto& m : methods) {
    const std::string name = m["name"].get<std::string>();
    const auto row = protocol.find("| `" + name + "` |");
    CHECK_MESSAGE(row != std::string::npos, name << " is not in PROTOCOL.md §4's table");
    if (row == std::string::npos) continue;
    // | `name` | control | immediate | auth | summary |
    const std::string line = protocol.substr(row, protocol.find('\n', row) - row);
    std::vector<std::string> cells;
    for (std::size_t at = 1; at < line.size();) {
      const auto next = line.find('|', at);
      if (next == std::string::npos) break;
      cells.push_back(line.substr(at, next - at));
      at = next + 1;
    }
    REQUIRE(cells.size() >= 4);
    const bool control = cells[1].find("✓") != std::string::npos;
    const bool immediate = cells[2].find("✓") != std::string::npos;
    CHECK_MESSAGE(control == m["requires_control"].get<bool>(), name << ": control column disagrees");
    CHECK_MESSAGE(immediate == m["immediate"].get<bool>(), name << ": immediate column disagrees");
  }
}
