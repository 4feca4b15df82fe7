// SPDX-License-Identifier: Apache-2.0
// tachyd over TCP on loopback: methods, errors, control, limits.
#include <doctest/doctest.h>

#include <string>

#include "daemon_fixture.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;

namespace {

nlohmann::json parse(const std::variant<std::string, protocol_client::TransportError>& line) {
  REQUIRE(std::holds_alternative<std::string>(line));
  return nlohmann::json::parse(std::get<std::string>(line));
}

}  // namespace

TEST_CASE("ping version and the method list") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  CHECK(expect_ok(client->call("system.version"))["protocol"] == 1);
  const auto methods = expect_ok(client->call("system.methods"))["methods"];
  std::set<std::string> names;
  for (const auto& m : methods) {
    names.insert(m["name"].get<std::string>());
    CHECK_FALSE(m["description"].get<std::string>().empty());
  }
  for (const char* expected : {"system.ping", "instrument.move", "instrument.measure", "instrument.stop",
                               "control.acquire", "events.subscribe", "scan.circle", "scan.points", "scan.grid",
                               "job.status", "job.result", "journal.export", "sim.truth"}) {
    CAPTURE(expected);
    CHECK(names.count(expected) == 1);
  }
}

TEST_CASE("moving and measuring need control and one client holds it") {
  DaemonFixture daemon;
  auto a = daemon.connect();
  auto b = daemon.connect();
  CHECK(error_code_of(a->call("instrument.move", {{"hz", 1.0}, {"v", 1.5}})) == "not_controller");
  CHECK(error_code_of(a->call("instrument.measure")) == "not_controller");
  expect_ok(a->call("control.acquire"));
  CHECK(error_code_of(b->call("control.acquire")) == "not_controller");
  CHECK(error_code_of(b->call("instrument.laser", {{"on", true}})) == "not_controller");
  // Reading needs no control.
  CHECK(expect_ok(b->call("instrument.angles")).contains("hz"));
  const auto moved = expect_ok(a->call("instrument.move", {{"hz", 1.0}, {"v", 1.5}}));
  CHECK(moved["hz"].get<double>() == doctest::Approx(1.0).epsilon(1e-4));
  // Control is released when its holder disconnects.
  a.reset();
  bool acquired = false;
  for (int i = 0; i < 100 && !acquired; ++i) {
    acquired = std::holds_alternative<nlohmann::json>(b->call("control.acquire"));
    if (!acquired) std::this_thread::sleep_for(10ms);
  }
  CHECK(acquired);
}

TEST_CASE("invalid params name the field and unknown params are refused") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  auto r = client->call("instrument.move", {{"hz", "north"}, {"v", 1.5}});
  REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
  CHECK(std::get<protocol_client::CallError>(r).code == -32602);
  CHECK(std::get<protocol_client::CallError>(r).message.find("params.hz") != std::string::npos);
  r = client->call("instrument.move", {{"hz", 1.0}, {"v", 1.5}, {"speed", 2}});
  REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
  CHECK(std::get<protocol_client::CallError>(r).message.find("speed") != std::string::npos);
  r = client->call("scan.circle", {{"radius", 0.05}, {"points", 40}});
  REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
  CHECK(std::get<protocol_client::CallError>(r).code == -32602);
  CHECK(error_code_of(client->call("no.such.method")) == "method_not_found");
}

TEST_CASE("protocol faults get their JSON-RPC codes and the connection stays usable") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  REQUIRE_FALSE(client->send_line("{not json"));
  CHECK(parse(client->read_line(5s))["error"]["code"] == -32700);
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","id":1,"method":"system.ping","params":{"x":NaN}})"));
  CHECK(parse(client->read_line(5s))["error"]["code"] == -32700);
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"1.0","id":1,"method":"system.ping"})"));
  CHECK(parse(client->read_line(5s))["error"]["code"] == -32600);
  REQUIRE_FALSE(client->send_line("[]"));
  CHECK(parse(client->read_line(5s))["error"]["code"] == -32600);
  // A batch: two answers in one array; the notification gets none.
  REQUIRE_FALSE(client->send_line(
      R"([{"jsonrpc":"2.0","id":1,"method":"system.ping"},{"jsonrpc":"2.0","method":"system.ping"},)"
      R"({"jsonrpc":"2.0","id":2,"method":"system.version"}])"));
  const auto batch = parse(client->read_line(5s));
  REQUIRE(batch.is_array());
  CHECK(batch.size() == 2);
  // A 1 MiB line: line_too_long, then business as usual.
  REQUIRE_FALSE(client->send_line(std::string(1 << 20, 'x')));
  const auto too_long = parse(client->read_line(5s));
  CHECK(too_long["error"]["data"]["code"] == "line_too_long");
  std::string garbage;
  for (int i = 0; i < 256; ++i) garbage.push_back(static_cast<char>(i == 10 ? 0 : i));
  REQUIRE_FALSE(client->send_line(garbage));
  CHECK(parse(client->read_line(5s))["error"]["code"] == -32700);
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
}

TEST_CASE("a measurement is journalled before it is answered") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  expect_ok(client->call("instrument.move", {{"hz", 0.3}, {"v", 1.55}}));
  const auto shot = expect_ok(client->call("instrument.measure", {{"mode", "standard"}}));
  CHECK(shot["d"].get<double>() > 0.5);
  CHECK(shot["point"].contains("x"));
  const auto listed = expect_ok(client->call("journal.list"));
  REQUIRE(listed["records"].size() == 1);
  CHECK(listed["records"][0]["id"] == shot["id"]);
  CHECK(listed["records"][0]["distance_m"].get<double>() == shot["d"].get<double>());
  const auto csv = expect_ok(client->call("journal.export", {{"format", "csv"}}));
  const std::string data = csv["data"].get<std::string>();
  CHECK(std::count(data.begin(), data.end(), '\n') == 2);  // header + one row
  // The file on disk holds it too.
  const auto path = daemon.journal_dir() / "station.jsonl";
  CHECK(std::filesystem::file_size(path) > 0);
}

TEST_CASE("an instrument that stops answering ends in instrument_timeout and the machine returns to idle") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  expect_ok(client->call("sim.fault", {{"fault", "stop_answering"}}));
  CHECK(error_code_of(client->call("instrument.measure")) == "instrument_timeout");
  expect_ok(client->call("sim.fault", {{"fault", "none"}}));
  const std::string state = testing::poll_state(*client, "idle", 100, 10ms);
  CHECK(state == "idle");
  CHECK(expect_ok(client->call("instrument.measure"))["d"].get<double>() > 0.0);
}

TEST_CASE("a client that disconnects mid-request does not disturb others") {
  DaemonFixture daemon;
  {
    auto leaving = daemon.connect();
    expect_ok(leaving->call("control.acquire"));
    REQUIRE_FALSE(leaving->send_line(R"({"jsonrpc":"2.0","id":7,"method":"instrument.move","params":{"hz":2.0,"v":1.4}})"));
  }
  auto other = daemon.connect();
  CHECK(expect_ok(other->call("system.ping"))["pong"] == true);
  bool acquired = false;
  for (int i = 0; i < 100 && !acquired; ++i) {
    acquired = std::holds_alternative<nlohmann::json>(other->call("control.acquire"));
    if (!acquired) std::this_thread::sleep_for(10ms);
  }
  CHECK(acquired);
}

TEST_CASE("after link_down the controller waits for the link and recovers by itself") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  expect_ok(client->call("sim.fault", {{"fault", "link_down"}}));
  CHECK(error_code_of(client->call("instrument.measure")) == "link_down");
  CHECK(error_code_of(client->call("instrument.angles")) == "link_down");
  expect_ok(client->call("sim.fault", {{"fault", "none"}}));
  // The link probe runs once a second.
  const std::string state = testing::poll_state(*client, "idle", 400, 10ms);
  CHECK(state == "idle");
  CHECK(expect_ok(client->call("instrument.measure"))["d"].get<double>() > 0.0);
}

TEST_CASE("a half-closed connection gets every answer including a last line without newline") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","id":1,"method":"system.ping"})"));
  // The second request lacks its newline: the raw socket write below adds none.
  const std::string last = R"({"jsonrpc":"2.0","id":2,"method":"system.version"})";
  REQUIRE(client->send_raw_and_half_close(last) == std::nullopt);
  CHECK(nlohmann::json::parse(std::get<std::string>(client->read_line(5s)))["id"] == 1);
  CHECK(nlohmann::json::parse(std::get<std::string>(client->read_line(5s)))["id"] == 2);
}
