// SPDX-License-Identifier: Apache-2.0
// tachyd's bounds over TCP on loopback (PROTOCOL.md §8): the connection cap,
// a subscriber that never reads, nesting depth, huge numbers, NaN/Infinity,
// over-long lines, binary garbage, clients that vanish mid-request, clients
// racing for control. After each, the daemon and other clients carry on.
#include <doctest/doctest.h>

#include <atomic>
#include <barrier>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"
#include "tachy/app/session.hpp"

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

/// Sends one raw line and returns the daemon's answer to it.
nlohmann::json round_trip(protocol_client::Client& client, const std::string& line) {
  REQUIRE_FALSE(client.send_line(line));
  return parse(client.read_line(5s));
}

std::string code_of(const nlohmann::json& response) {
  if (!response.contains("error")) return "";
  return response["error"]["data"].value("code", std::string{});
}

/// Shrinks the output queue per connection (and, when > 0, the kernel's send
/// buffer) for the connections accepted from now on.
void set_output_limits(DaemonFixture& daemon, std::size_t max_queued_bytes, int socket_send_buffer_bytes = 0) {
  daemon.on_daemon([=](app::Daemon& d) {
    app::SessionLimits limits;
    limits.max_queued_bytes = max_queued_bytes;
    limits.socket_send_buffer_bytes = socket_send_buffer_bytes;
    d.server().set_limits(limits);
    return 0;
  });
}

/// Retries `f` (which answers true once it got what it wanted) while the
/// daemon catches up with a disconnect; no timing is asserted.
template <typename F>
bool eventually(F f) {
  for (int i = 0; i < 500; ++i) {
    if (f()) return true;
    std::this_thread::sleep_for(10ms);
  }
  return false;
}

}  // namespace

TEST_CASE("a connection beyond the cap is told too_many_clients and closed while the others carry on") {
  DaemonFixture daemon;
  daemon.on_daemon([](app::Daemon& d) {
    d.server().set_max_clients(3);
    return 0;
  });
  std::vector<std::unique_ptr<protocol_client::Client>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(daemon.connect());
    CHECK(expect_ok(clients.back()->call("system.ping"))["pong"] == true);
  }
  {
    // One that only listens reads the refusal, then the close.
    auto refused = daemon.connect();
    const auto refusal = parse(refused->read_line(5s));
    CHECK(refusal["error"]["code"] == -32005);
    CHECK(refusal["id"].is_null());
    CHECK(code_of(refusal) == "too_many_clients");
    CHECK(std::holds_alternative<protocol_client::TransportError>(refused->read_line(5s)));
  }
  {
    // One that talks at once still gets the refusal, not a reset.
    auto eager = daemon.connect();
    CHECK(error_code_of(eager->call("system.ping")) == "too_many_clients");
  }
  for (auto& client : clients) CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  // A freed slot is usable again.
  clients.pop_back();
  CHECK(eventually([&] {
    auto next = daemon.connect();
    return std::holds_alternative<nlohmann::json>(next->call("system.ping"));
  }));
}

TEST_CASE("a subscriber that never reads loses events with a count and bounded memory") {
  DaemonFixture daemon;
  constexpr std::size_t kQueueBytes = 64 * 1024;
  set_output_limits(daemon, kQueueBytes, 8192);  // the kernel must not absorb the backlog
  // The sleeper's own receive buffer keeps its kernel default (about 128 KiB
  // before it ever reads): shrinking it on an open connection stalls TCP.
  auto sleeper = daemon.connect();
  expect_ok(sleeper->call("events.subscribe", {{"topics", {"measurements", "progress", "state"}}}));

  auto controller = daemon.connect();
  auto bystander = daemon.connect();
  expect_ok(controller->call("control.acquire"));
  // 30 × 30 directions: about 900 × 600 bytes of events, several times the
  // 32 KiB event share of the queue plus the two kernel socket buffers.
  const auto job = expect_ok(controller->call(
      "scan.grid", {{"hz_min", 0.2}, {"hz_max", 0.49}, {"v_min", 1.3}, {"v_max", 1.59}, {"step_rad", 0.01}}));
  const auto job_id = job["job_id"].get<std::uint64_t>();
  CHECK(job["total"] == 900);
  std::string state;
  for (int i = 0; i < 6000 && state != "done"; ++i) {
    state = expect_ok(controller->call("job.status", {{"job_id", job_id}}))["state"].get<std::string>();
    // The daemon keeps serving everybody else meanwhile.
    CHECK(expect_ok(bystander->call("system.ping"))["pong"] == true);
    if (state != "done") std::this_thread::sleep_for(5ms);
  }
  REQUIRE(state == "done");

  const auto [dropped, queued] = daemon.on_daemon([](app::Daemon& d) {
    std::uint64_t dropped_events = 0;
    std::size_t queued_bytes = 0;
    for (const auto& session : d.server().sessions()) {
      if (session->subscribed(app::Topic::measurements)) {
        dropped_events = session->dropped_events();
        queued_bytes = session->queued_bytes();
      }
    }
    return std::pair{dropped_events, queued_bytes};
  });
  CHECK(dropped > 0);
  CHECK(queued <= kQueueBytes);

  // The sleeper wakes up: it reads what was kept, then learns how much was
  // lost with the next event.
  std::uint64_t told = 0;
  std::size_t events = 0;
  while (true) {
    auto line = sleeper->read_line(300ms);
    if (!std::holds_alternative<std::string>(line)) break;
    const auto message = nlohmann::json::parse(std::get<std::string>(line));
    ++events;
    if (message["method"] == "event.dropped") told += message["params"]["count"].get<std::uint64_t>();
  }
  CHECK(events > 0);
  const auto shot = expect_ok(controller->call("instrument.measure"));
  bool saw_shot = false;
  while (!saw_shot) {
    const auto message = parse(sleeper->read_line(5s));
    if (message["method"] == "event.dropped") told += message["params"]["count"].get<std::uint64_t>();
    saw_shot = message["method"] == "event.measurements" && message["params"]["id"] == shot["id"];
  }
  const auto subscription = expect_ok(sleeper->call("events.subscribe", {{"topics", {"state"}}}));
  CHECK(told > 0);
  CHECK(subscription["dropped"].get<std::uint64_t>() == told);
  CHECK(told >= dropped);
}

TEST_CASE("nesting is bounded at depth 64") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  const auto nested = [](std::size_t depth) {
    // depth counts the request object itself, as the parser does.
    return R"({"jsonrpc":"2.0","id":1,"method":"system.ping","params":{"a":)" + std::string(depth - 2, '[') +
           std::string(depth - 2, ']') + "}}";
  };
  // Depth 64 parses: the method then refuses the unknown param.
  CHECK(code_of(round_trip(*client, nested(64))) == "invalid_params");
  CHECK(code_of(round_trip(*client, nested(65))) == "parse_error");
  // Far deeper, and unbalanced, is refused before anything is built.
  CHECK(code_of(round_trip(*client, std::string(60000, '['))) == "parse_error");
  CHECK(code_of(round_trip(*client, std::string(60000, '{'))) == "parse_error");
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
}

TEST_CASE("huge numbers are refused or range-checked and ids of any size come back") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  // Too large for a double: a parse error with id null.
  const auto overflow = round_trip(*client, R"({"jsonrpc":"2.0","id":1,"method":"instrument.move","params":{"hz":1e400,"v":1}})");
  CHECK(code_of(overflow) == "parse_error");
  CHECK(overflow["id"].is_null());
  // Finite but absurd: invalid params naming the field.
  const auto absurd = round_trip(*client, R"({"jsonrpc":"2.0","id":2,"method":"instrument.move","params":{"hz":1e308,"v":1}})");
  CHECK(code_of(absurd) == "invalid_params");
  CHECK(absurd["error"]["data"]["errors"][0]["field"] == "params.hz");
  // Integers beyond 64 bits become doubles and fail an integer range check.
  const auto wide = round_trip(*client, R"({"jsonrpc":"2.0","id":3,"method":"job.status","params":{"job_id":123456789012345678901234567890}})");
  CHECK(code_of(wide) == "invalid_params");
  // Ids are echoed exactly.
  CHECK(round_trip(*client, R"({"jsonrpc":"2.0","id":18446744073709551615,"method":"system.ping"})")["id"] ==
        18446744073709551615ULL);
  CHECK(round_trip(*client, R"({"jsonrpc":"2.0","id":-9223372036854775807,"method":"system.ping"})")["id"] ==
        -9223372036854775807LL);
  CHECK(round_trip(*client, R"({"jsonrpc":"2.0","id":1e300,"method":"system.ping"})")["id"].get<double>() == 1e300);
  // Underflow is zero, a valid angle.
  CHECK(round_trip(*client, R"({"jsonrpc":"2.0","id":4,"method":"instrument.move","params":{"hz":1e-400,"v":1.5}})")
            .contains("result"));
}

TEST_CASE("NaN and Infinity tokens are parse errors wherever they appear") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  for (const char* token : {"NaN", "nan", "Infinity", "-Infinity", "inf", "-inf", "+1", "0x10", ".5", "1."}) {
    CAPTURE(token);
    const auto in_params = round_trip(*client, std::string(R"({"jsonrpc":"2.0","id":1,"method":"instrument.move","params":{"hz":)") +
                                                 token + R"(,"v":1}})");
    CHECK(code_of(in_params) == "parse_error");
    const auto as_id = round_trip(*client, std::string(R"({"jsonrpc":"2.0","method":"system.ping","id":)") + token + "}");
    CHECK(code_of(as_id) == "parse_error");
  }
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
}

TEST_CASE("a 1 MiB line answers line_too_long and the connection stays usable") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  auto other = daemon.connect();
  // A request padded to 1 MiB, sent in one piece…
  const std::string pad(1 << 20, 'x');
  const auto answer =
      round_trip(*client, R"({"jsonrpc":"2.0","id":1,"method":"system.ping","params":{"pad":")" + pad + "\"}}");
  CHECK(answer["error"]["code"] == -32004);
  CHECK(answer["id"].is_null());
  CHECK(answer["error"]["data"]["max_line_bytes"] == 65536);
  CHECK(answer["error"]["data"]["discarded_bytes"].get<std::uint64_t>() > (1U << 20));
  // …and once more in many small pieces with CRLF: the same single answer.
  for (int i = 0; i < 64; ++i) REQUIRE(client->send_raw_chunk(std::string(16384, 'y')) == std::nullopt);
  REQUIRE(client->send_raw_chunk("\r\n") == std::nullopt);
  const auto chunked = parse(client->read_line(5s));
  CHECK(code_of(chunked) == "line_too_long");
  CHECK(chunked["error"]["data"]["discarded_bytes"] == 64 * 16384);
  // The line right after is served normally, on both connections.
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  CHECK(expect_ok(other->call("system.ping"))["pong"] == true);
  // Exactly at the limit is still a line (a parse error, being x's).
  CHECK(code_of(round_trip(*client, std::string(65536, 'x'))) == "parse_error");
}

TEST_CASE("binary garbage is answered with errors and harms nobody") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  auto other = daemon.connect();
  std::mt19937 rng(20241212);
  std::uniform_int_distribution<int> byte(0, 255);
  std::string garbage;
  for (int i = 0; i < 200000; ++i) garbage.push_back(static_cast<char>(byte(rng)));
  // Count the lines the daemon will answer: every non-blank one.
  std::size_t expected = 0;
  std::size_t start = 0;
  while (start <= garbage.size()) {
    std::size_t end = garbage.find('\n', start);
    if (end == std::string::npos) break;  // the tail is completed by the newline below
    std::string_view line(garbage.data() + start, end - start);
    if (line.find_first_not_of(" \t\r") != std::string_view::npos) ++expected;
    start = end + 1;
  }
  const std::string tail = garbage.substr(start);
  if (tail.find_first_not_of(" \t\r") != std::string::npos) ++expected;
  REQUIRE(client->send_raw_chunk(garbage) == std::nullopt);
  REQUIRE(client->send_raw_chunk("\n") == std::nullopt);
  for (std::size_t i = 0; i < expected; ++i) {
    const auto answer = parse(client->read_line(5s));
    const auto code = code_of(answer);
    CHECK((code == "parse_error" || code == "invalid_request" || code == "line_too_long"));
  }
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  CHECK(expect_ok(other->call("system.ping"))["pong"] == true);
}

TEST_CASE("clients that vanish mid-line or mid-request leave the daemon serving") {
  DaemonFixture daemon;
  {
    auto half = daemon.connect();
    REQUIRE(half->send_raw_chunk(R"({"jsonrpc":"2.0","id":1,"method":"system.pi)") == std::nullopt);
  }
  {
    auto mover = daemon.connect();
    expect_ok(mover->call("control.acquire"));
    // A move and a shot queued behind it, then gone before any answer.
    REQUIRE_FALSE(mover->send_line(R"({"jsonrpc":"2.0","id":2,"method":"instrument.move","params":{"hz":2.0,"v":1.4}})"));
    REQUIRE_FALSE(mover->send_line(R"({"jsonrpc":"2.0","id":3,"method":"instrument.measure"})"));
  }
  auto survivor = daemon.connect();
  CHECK(expect_ok(survivor->call("system.ping"))["pong"] == true);
  // Control went with the vanished client; the machine settles to idle.
  CHECK(eventually([&] { return std::holds_alternative<nlohmann::json>(survivor->call("control.acquire")); }));
  CHECK(eventually([&] { return expect_ok(survivor->call("system.status"))["state"] == "idle"; }));
  CHECK(expect_ok(survivor->call("instrument.measure"))["d"].get<double>() > 0.0);
  CHECK(eventually([&] { return expect_ok(survivor->call("system.status"))["clients"] == 1; }));
}

TEST_CASE("two clients racing for control: exactly one wins each round") {
  DaemonFixture daemon;
  auto a = daemon.connect();
  auto b = daemon.connect();
  constexpr int kRounds = 25;
  for (int round = 0; round < kRounds; ++round) {
    CAPTURE(round);
    std::barrier start(2);
    std::string a_code;
    std::string b_code;
    std::thread ta([&] {
      start.arrive_and_wait();
      const auto r = a->call("control.acquire");
      a_code = std::holds_alternative<nlohmann::json>(r) ? "ok" : error_code_of(r);
    });
    std::thread tb([&] {
      start.arrive_and_wait();
      const auto r = b->call("control.acquire");
      b_code = std::holds_alternative<nlohmann::json>(r) ? "ok" : error_code_of(r);
    });
    ta.join();
    tb.join();
    CHECK(((a_code == "ok" && b_code == "not_controller") || (a_code == "not_controller" && b_code == "ok")));
    // The winner alone may switch the laser; then it lets go.
    auto& winner = a_code == "ok" ? a : b;
    auto& loser = a_code == "ok" ? b : a;
    CHECK(error_code_of(loser->call("instrument.laser", {{"on", true}})) == "not_controller");
    CHECK(expect_ok(winner->call("instrument.laser", {{"on", round % 2 == 0}}))["on"] == (round % 2 == 0));
    expect_ok(winner->call("control.release"));
  }
}

TEST_CASE("too many requests in flight are refused each with its own id") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  // 40 requests written at once behind a request that occupies the queue:
  // at most 32 are admitted, the rest answer too_many_requests.
  std::string lines;
  for (int i = 1; i <= 40; ++i) {
    lines += R"({"jsonrpc":"2.0","method":"journal.list","id":)" + std::to_string(i) + "}\n";
  }
  REQUIRE(client->send_raw_chunk(lines) == std::nullopt);
  std::set<int> ids;
  int refused = 0;
  for (int i = 0; i < 40; ++i) {
    const auto answer = parse(client->read_line(5s));
    ids.insert(answer["id"].get<int>());
    if (code_of(answer) == "too_many_requests") {
      CHECK(answer["error"]["code"] == -32006);
      ++refused;
    }
  }
  CHECK(ids.size() == 40);
  // How many are refused depends on how fast the daemon works through them;
  // the bound is what matters: never more than 32 admitted at once.
  CHECK(refused > 0);
  CHECK(refused <= 8);
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
}

TEST_CASE("a batch whose reply outgrows the output queue stops running members and closes") {
  // A batch is answered with one line, so its reply must fit the output
  // queue as a whole. Once it cannot, the remaining members must not run (nor
  // their answers be held): 600 shots at about 300 bytes of answer each pass a
  // 64 KiB queue after about 220.
  DaemonFixture daemon;
  constexpr std::size_t kQueueBytes = 64 * 1024;
  set_output_limits(daemon, kQueueBytes);
  auto greedy = daemon.connect();
  expect_ok(greedy->call("control.acquire"));
  nlohmann::json batch = nlohmann::json::array();
  for (int i = 0; i < 600; ++i) batch.push_back({{"jsonrpc", "2.0"}, {"method", "instrument.measure"}, {"id", i}});
  REQUIRE_FALSE(greedy->send_line(batch.dump()));
  CHECK(std::holds_alternative<protocol_client::TransportError>(greedy->read_line(10s)));

  auto other = daemon.connect();
  const auto records = expect_ok(other->call("system.status"))["journal_records"].get<std::size_t>();
  MESSAGE(records << " of 600 batch members ran before the reply passed " << kQueueBytes << " bytes");
  CHECK(records > 0);
  CHECK(records < 400);  // far fewer than all 600: the rest never ran
  // A batch whose reply fits is answered as before.
  expect_ok(other->call("control.acquire"));
  nlohmann::json small = nlohmann::json::array();
  for (int i = 0; i < 20; ++i) small.push_back({{"jsonrpc", "2.0"}, {"method", "instrument.measure"}, {"id", i}});
  REQUIRE_FALSE(other->send_line(small.dump()));
  const auto reply = parse(other->read_line(10s));
  REQUIRE(reply.is_array());
  CHECK(reply.size() == 20);
}

TEST_CASE("answers the kernel cannot take at once arrive whole and in order") {
  // The client first asks for far more than the kernel buffers hold without
  // reading, so the rest waits in the daemon's own queue; then it reads one
  // answer per further request it sends. Each later answer must wait behind
  // the queued ones even when the kernel has room again.
  DaemonFixture daemon;
  set_output_limits(daemon, 4 * 1024 * 1024, 4096);
  auto client = daemon.connect();
  constexpr int kLarge = 100;  // system.methods: several kilobytes each
  constexpr int kTotal = 2 * kLarge;
  std::string lines;
  for (int id = 1; id <= kLarge; ++id) {
    lines += R"({"jsonrpc":"2.0","method":"system.methods","id":)" + std::to_string(id) + "}\n";
  }
  REQUIRE_FALSE(client->send_line(lines.substr(0, lines.size() - 1)));
  std::this_thread::sleep_for(200ms);  // the answers pile up unread
  std::size_t large_bytes = 0;
  for (int id = 1; id <= kTotal; ++id) {
    if (id + kLarge <= kTotal) {
      REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","method":"system.ping","id":)" + std::to_string(id + kLarge) +
                                      "}"));
    }
    const auto line = client->read_line(5s);
    REQUIRE(std::holds_alternative<std::string>(line));
    const auto answer = nlohmann::json::parse(std::get<std::string>(line));
    REQUIRE(answer["id"] == id);
    if (id <= kLarge) {
      large_bytes += std::get<std::string>(line).size();
      CHECK(answer["result"]["methods"].size() > 20);
    } else {
      CHECK(answer["result"]["pong"] == true);
    }
  }
  // The premise: more than the client's receive buffer (128 KiB by default
  // before it reads) and the daemon's send buffer could hold.
  CHECK(large_bytes > 256 * 1024);
}
