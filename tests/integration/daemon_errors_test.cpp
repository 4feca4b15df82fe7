// SPDX-License-Identifier: Apache-2.0
// Every error code of PROTOCOL.md §7.2 that an instrument, the journal or a
// handler bug produces, over TCP, from a daemon on a scripted instrument
// (scripted_daemon.hpp). The protocol-level codes are reached in
// daemon_protocol_test.cpp and daemon_limits_test.cpp; the table at the end
// of this file lists which test reaches which code.
#include <doctest/doctest.h>

#include <string>
#include <thread>

#include "daemon_fixture.hpp"
#include "scripted_daemon.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::error_code_of;
using testing::expect_ok;
using testing::ScriptedDaemon;

namespace {

protocol_client::CallError expect_error(const protocol_client::CallResult& r) {
  REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
  return std::get<protocol_client::CallError>(r);
}

/// Polls system.status until the machine is idle again (faults stop the
/// motors first; a lost link waits for the once-a-second probe).
std::string wait_for_idle(protocol_client::Client& client) { return testing::poll_state(client, "idle", 500, 10ms); }

struct HalCase {
  hal::ErrorCode hal_code;
  const char* wire_code;
  int number;
};

}  // namespace

TEST_CASE("every instrument error reaches the client with its number and stable code") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const HalCase cases[] = {
      {hal::ErrorCode::no_target, "no_target", -32010},
      {hal::ErrorCode::timeout, "instrument_timeout", -32011},
      {hal::ErrorCode::link_down, "link_down", -32012},
      {hal::ErrorCode::motor_error, "motor_error", -32013},
      {hal::ErrorCode::not_supported, "not_supported", -32014},
      {hal::ErrorCode::out_of_range, "out_of_range", -32015},
      {hal::ErrorCode::cancelled, "cancelled", -32016},
      {hal::ErrorCode::instrument_fault, "instrument_fault", -32017},
      {hal::ErrorCode::decode_error, "decode_error", -32018},
      {hal::ErrorCode::busy, "busy", -32001},
  };
  for (const auto& c : cases) {
    CAPTURE(c.wire_code);
    daemon.fail_next(hal::Error{c.hal_code, std::string{"scripted "} + c.wire_code, std::nullopt});
    const auto error = expect_error(client->call("instrument.measure"));
    CHECK(error.code == c.number);
    CHECK(error.stable_code() == c.wire_code);
    CHECK(error.message == std::string{"scripted "} + c.wire_code);
    // Faults return to idle once the motors are stopped (or the link answers).
    CHECK(wait_for_idle(*client) == "idle");
    CHECK(expect_ok(client->call("instrument.measure"))["d"].get<double>() == doctest::Approx(5.0));
  }
}

TEST_CASE("the instrument's own return code travels in error data") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  daemon.fail_next(hal::Error{hal::ErrorCode::instrument_fault, "EDM error", hal::InstrumentCode{1292, "TMC_DIST_ERROR"}});
  const auto error = expect_error(client->call("instrument.measure"));
  CHECK(error.stable_code() == "instrument_fault");
  CHECK(error.data["grc"] == 1292);
  CHECK(error.data["grc_name"] == "TMC_DIST_ERROR");
  CHECK(wait_for_idle(*client) == "idle");
  // A move fails the same way and changes nothing.
  daemon.fail_next(hal::Error{hal::ErrorCode::motor_error, "servo", hal::InstrumentCode{8710, "AUT_RC_MOTOR_ERROR"}});
  const auto move_error = expect_error(client->call("instrument.move", {{"hz", 1.0}, {"v", 1.2}}));
  CHECK(move_error.stable_code() == "motor_error");
  CHECK(move_error.data["grc"] == 8710);
  CHECK(wait_for_idle(*client) == "idle");
  CHECK(expect_ok(client->call("instrument.angles"))["hz"].get<double>() == doctest::Approx(0.5));
}

TEST_CASE("a journal that cannot be written answers journal_error and reports no measurement") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  daemon.fail_journal(true);
  const auto error = expect_error(client->call("instrument.measure"));
  CHECK(error.code == -32022);
  CHECK(error.stable_code() == "journal_error");
  CHECK(expect_ok(client->call("journal.list"))["total"] == 0);
  daemon.fail_journal(false);
  CHECK(wait_for_idle(*client) == "idle");
  CHECK(expect_ok(client->call("instrument.measure"))["id"] == 1);
}

TEST_CASE("a handler that throws answers internal_error and the connection survives") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  const auto error = expect_error(client->call("test.throw"));
  CHECK(error.code == -32603);
  CHECK(error.stable_code() == "internal_error");
  CHECK(error.message.find("test.throw") != std::string::npos);
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
}

TEST_CASE("job errors not_found and not_ready and a busy instrument") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  auto other = daemon.connect();
  CHECK(expect_error(client->call("job.status", {{"job_id", 99}})).code == -32020);
  CHECK(error_code_of(client->call("job.result", {{"job_id", 99}})) == "not_found");
  expect_ok(client->call("control.acquire"));
  // The job's first move is held by the instrument: the job runs, unfinished.
  daemon.hold_next();
  const nlohmann::json targets = nlohmann::json::array({{{"hz", 0.1}, {"v", 1.5}}, {{"hz", 0.2}, {"v", 1.5}}});
  const auto id = expect_ok(client->call("scan.points", {{"targets", targets}}))["job_id"].get<std::uint64_t>();
  REQUIRE(daemon.wait_until_holding());
  const auto not_ready = expect_error(client->call("job.result", {{"job_id", id}}));
  CHECK(not_ready.code == -32021);
  CHECK(not_ready.stable_code() == "not_ready");
  // The state machine refuses an operation while the job runs, naming its state.
  const auto busy = expect_error(client->call("instrument.measure"));
  CHECK(busy.stable_code() == "busy");
  CHECK(busy.data["state"] == "job_running");
  // Reading clients are refused the same way, and are otherwise unaffected.
  CHECK(error_code_of(other->call("instrument.angles")) == "busy");
  CHECK(expect_ok(other->call("system.ping"))["pong"] == true);
  daemon.release();
  std::string state;
  for (int i = 0; i < 500 && state != "done"; ++i) {
    state = expect_ok(client->call("job.status", {{"job_id", id}}))["state"].get<std::string>();
    if (state != "done") std::this_thread::sleep_for(10ms);
  }
  CHECK(state == "done");
  CHECK(expect_ok(client->call("job.result", {{"job_id", id}}))["points"].size() == 2);
}

TEST_CASE("instrument.stop cancels a held operation and the requester gets cancelled") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  auto stopper = daemon.connect();
  expect_ok(client->call("control.acquire"));
  daemon.hold_next();
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","id":5,"method":"instrument.move","params":{"hz":1.0,"v":1.0}})"));
  REQUIRE(daemon.wait_until_holding());
  // Any client may stop; stopping needs no control.
  const auto stopped = expect_ok(stopper->call("instrument.stop"));
  CHECK(stopped["state"] == "idle");
  const auto reply = nlohmann::json::parse(std::get<std::string>(client->read_line(5s)));
  CHECK(reply["id"] == 5);
  CHECK(reply["error"]["data"]["code"] == "cancelled");
  CHECK(reply["error"]["code"] == -32016);
}

// Which test reaches which error code of PROTOCOL.md §7.2:
//   parse_error, invalid_request, method_not_found, line_too_long:
//       daemon_protocol_test "protocol faults get their JSON-RPC codes…",
//       daemon_limits_test (nesting, numbers, NaN, garbage, 1 MiB line)
//   invalid_params: daemon_protocol_test "invalid params name the field…",
//       daemon_methods_test (face II V, journal paging limits)
//   internal_error, journal_error, no_target … decode_error, busy (from the
//       instrument), not_found: this file
//   not_ready: this file, daemon_jobs_test
//   busy (state machine): this file (a running job)
//   not_controller: daemon_protocol_test, daemon_limits_test (control race)
//   unauthorized: daemon_auth_test
//   too_many_clients, too_many_requests: daemon_limits_test
//   cancelled (stop): this file, daemon_jobs_test
