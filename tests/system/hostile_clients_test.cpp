// SPDX-License-Identifier: Apache-2.0
// Hostile clients against the real tachyd: a `tachyd --hal sim`
// process on loopback, attacked over raw sockets with what a broken or
// malicious client can send. Every case asserts the specific answer
// PROTOCOL.md gives (error.code and error.data.code) or a clean close, and
// after every case the daemon must still be up and serving.
//
// Every line the daemon sends is checked against the protocol document it
// answers system.schema with (a response to a known request against that
// method's schemas); a line that breaks it fails the case, naming the JSON
// pointer.
//
// Throughout, a well-behaved client on its own connection pings the daemon
// (a ping every 5 ms) and must see no error, no lost answer and no answer
// slower than kPingerLatencyBound. The bound is generous on purpose: it has
// to hold on a loaded 2-core CI machine under ASan, where the scheduler alone
// can delay a process by a few hundred milliseconds. Measured figures are in
// docs/results.md ("Hostile clients and load"); the harness prints them when
// the test process ends.
//
// The daemon runs with --idle-timeout 2 (the slowloris and half-open cases
// then take seconds, not minutes), --max-clients 16 (the flood needs few
// sockets) and --time-scale 4 (a half-turn takes about 0.45 s, long enough to
// stop it mid-way, short enough to keep the test quick).
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon_schema.hpp"
#include "raw_connection.hpp"
#include "tachyd_process.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using tachy::testing::RawConnection;
using tachy::testing::TachydProcess;
using Status = RawConnection::Status;

constexpr auto kPingerLatencyBound = 1000ms;
constexpr unsigned kIdleTimeoutS = 2;
constexpr unsigned kMaxClients = 16;
constexpr std::size_t kMaxLineBytes = 65536;
constexpr auto kAnswerTimeout = 5000ms;
/// Bound on tachyd's RSS growth while one hostile client works (measured:
/// under 7 MiB in release).
constexpr long kRssGrowthBoundKb = 16 * 1024;
/// A subscriber that does not read for a few seconds at 50 Hz: far below the 2 MiB event budget.
constexpr long kIdleSubscriberGrowthBoundKb = 4096;
/// The RSS bounds hold in the release build (the README's test command runs
/// them). Under ASan the allocator keeps freed memory in its quarantine (256
/// MiB by default) and pads every block, so RSS measures the allocator, not
/// tachyd (386 MB for the 4 MiB-queue case); there the growth is reported only.
/// Under TSan every page tachyd touches also maps shadow memory several times
/// its size, so RSS again measures the sanitizer (21 MB for the batch reply).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kRssIsMeaningful = false;
#else
constexpr bool kRssIsMeaningful = true;
#endif
/// How long tachyd may take to fill a non-reading client's 4 MiB queue: TSan
/// runs tachyd 5-15 times slower, which the release and ASan builds are not.
#if defined(__SANITIZE_THREAD__)
constexpr auto kQueueFillTimeout = 60000ms;
#else
constexpr auto kQueueFillTimeout = 10000ms;
#endif

std::string request_line(const std::string& method, const json& id = 1, const json& params = nullptr) {
  json request{{"jsonrpc", "2.0"}, {"method", method}, {"id", id}};
  if (!params.is_null()) request["params"] = params;
  return request.dump() + "\n";
}

std::string notification_line(const std::string& method) {
  return json{{"jsonrpc", "2.0"}, {"method", method}}.dump() + "\n";
}

/// One line holding a batch of `members` calls of `method`, ids 0, 1, …
std::string batch_line(const std::string& method, int members) {
  json batch = json::array();
  for (int i = 0; i < members; ++i) batch.push_back({{"jsonrpc", "2.0"}, {"method", method}, {"id", i}});
  return batch.dump() + "\n";
}

/// Resident memory of a process, from /proc/PID/status (kB).
long rss_kb(pid_t pid) {
  std::ifstream status("/proc/" + std::to_string(pid) + "/status");
  std::string key;
  while (status >> key) {
    if (key == "VmRSS:") {
      long kb = 0;
      status >> kb;
      return kb;
    }
    status.ignore(4096, '\n');
  }
  return -1;
}

/// The well-behaved client: pings on its own connection until stopped and
/// records every latency and every deviation from {"result":{"pong":true}}.
class Pinger {
 public:
  Pinger(std::uint16_t port, std::shared_ptr<const json> schema)
      : schema_(std::move(schema)), thread_([this, port] { run(port); }) {}
  ~Pinger() {
    stop_ = true;
    thread_.join();
  }

  std::uint64_t errors() const { return errors_; }
  std::uint64_t pings() const { return pings_; }
  std::chrono::microseconds worst() const { return std::chrono::microseconds(worst_us_.load()); }
  std::string first_error() const {
    std::lock_guard lock(mutex_);
    return first_error_;
  }
  /// p50, p99 and worst of every latency so far (µs).
  std::vector<long> percentiles() const {
    std::lock_guard lock(mutex_);
    if (latencies_us_.empty()) return {0, 0, 0};
    auto sorted = latencies_us_;
    std::sort(sorted.begin(), sorted.end());
    const auto at = [&](double q) { return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))]; };
    return {at(0.5), at(0.99), sorted.back()};
  }

 private:
  void fail(const std::string& why) {
    ++errors_;
    std::lock_guard lock(mutex_);
    if (first_error_.empty()) first_error_ = why;
  }

  void run(std::uint16_t port) {
    auto connection = RawConnection::open(port);
    if (!connection) {
      fail("cannot connect");
      return;
    }
    for (std::uint64_t id = 1; !stop_; ++id) {
      const auto sent = std::chrono::steady_clock::now();
      if (!connection->send(request_line("system.ping", id))) {
        fail("send failed: the daemon closed the pinger's connection");
        return;
      }
      const auto answer = connection->read_line(kAnswerTimeout);
      const auto latency = std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now() - sent);
      if (answer.status != Status::line) {
        fail(answer.status == Status::timeout ? "no answer within 5 s" : "the daemon closed the pinger's connection");
        return;
      }
      const json response = json::parse(answer.line, nullptr, false);
      if (response.is_discarded() || response.value("id", json()) != id || !response.contains("result") ||
          response["result"] != json{{"pong", true}}) {
        fail("unexpected answer: " + answer.line);
      } else if (auto broken = tachy::testing::daemon_line_violations(*schema_, "system.ping", nullptr, response);
                 !broken.empty()) {
        fail(broken);
      }
      ++pings_;
      worst_us_ = std::max<long>(worst_us_, latency.count());
      {
        std::lock_guard lock(mutex_);
        latencies_us_.push_back(latency.count());
      }
      std::this_thread::sleep_for(5ms);
    }
  }

  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> errors_{0};
  std::atomic<std::uint64_t> pings_{0};
  std::atomic<long> worst_us_{0};
  mutable std::mutex mutex_;
  std::string first_error_;
  std::vector<long> latencies_us_;
  std::shared_ptr<const json> schema_;
  std::thread thread_;  // last: started once everything it touches exists
};

/// One daemon and one pinger for the whole test process (each ctest test is
/// its own process, so each TEST_CASE gets a fresh daemon).
class Harness {
 public:
  Harness()
      : dir_(fs::temp_directory_path() / ("tachy-hostile-" + std::to_string(getpid()))),
        daemon_(start(dir_)) {
    const auto port = daemon_.wait_for_port(20s);
    if (!port) FAIL("tachyd did not start:\n" << daemon_.log_text());
    port_ = *port;
    rss_at_start_kb_ = rss_kb(daemon_.pid());
    schema_ = fetch_schema(port_);
    pinger_ = std::make_unique<Pinger>(port_, schema_);
  }
  ~Harness() {
    const auto p = pinger_->percentiles();
    const long rss_end = rss_kb(daemon_.pid());
    std::printf("hostile clients: well-behaved client %llu pings, %llu errors, latency p50 %ld us, p99 %ld us, "
                "worst %ld us (bound %lld ms); tachyd RSS %ld kB at start, %ld kB at end\n",
                static_cast<unsigned long long>(pinger_->pings()),
                static_cast<unsigned long long>(pinger_->errors()), p[0], p[1], p[2],
                static_cast<long long>(kPingerLatencyBound.count()), rss_at_start_kb_, rss_end);
    pinger_.reset();
    daemon_.kill_now();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  std::uint16_t port() const { return port_; }
  /// The daemon's protocol document (its system.schema answer).
  const json& schema() const { return *schema_; }
  TachydProcess& daemon() { return daemon_; }
  Pinger& pinger() { return *pinger_; }

 private:
  static TachydProcess start(const fs::path& dir) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    return TachydProcess(TACHY_TACHYD_PATH,
                         {"--hal", "sim", "--listen", "127.0.0.1:0", "--journal", dir.string(), "--seed", "7",
                          "--time-scale", "4", "--idle-timeout", std::to_string(kIdleTimeoutS), "--max-clients",
                          std::to_string(kMaxClients)},
                         dir / "tachyd.log");
  }

  static std::shared_ptr<const json> fetch_schema(std::uint16_t port) {
    auto connection = RawConnection::open(port);
    REQUIRE(connection != nullptr);
    REQUIRE(connection->send(request_line("system.schema", "schema")));
    const auto answer = connection->read_line(20s);
    REQUIRE(answer.status == Status::line);
    const json response = json::parse(answer.line, nullptr, false);
    REQUIRE_MESSAGE(response.contains("result"), "system.schema: " << answer.line.substr(0, 500));
    return std::make_shared<const json>(response["result"]);
  }

  fs::path dir_;
  TachydProcess daemon_;
  std::uint16_t port_ = 0;
  std::shared_ptr<const json> schema_;
  long rss_at_start_kb_ = 0;
  std::unique_ptr<Pinger> pinger_;
};

Harness& harness() {
  static Harness instance;
  return instance;
}

std::unique_ptr<RawConnection> connect() {
  auto connection = RawConnection::open(harness().port());
  REQUIRE(connection != nullptr);
  return connection;
}

/// A line the daemon sent, parsed and checked against its protocol document
/// (`method`, `params`: the request it answers, when known); fails the case
/// when it is not JSON or breaks the document.
json checked_line(const std::string& line, std::string_view method = {}, const json& params = nullptr) {
  auto [message, broken] = tachy::testing::parse_daemon_text(harness().schema(), line, method, params);
  REQUIRE_MESSAGE(broken.empty(), broken);
  return message;
}

/// The next answer on `connection`, parsed and checked; fails the case on a
/// timeout or close.
json next_answer(RawConnection& connection, std::chrono::milliseconds timeout = kAnswerTimeout,
                 std::string_view method = {}, const json& params = nullptr) {
  const auto answer = connection.read_line(timeout);
  REQUIRE_MESSAGE(answer.status == Status::line,
                  (std::string(answer.status == Status::timeout ? "no answer in time" : "connection closed: ") +
                   answer.line));
  return checked_line(answer.line, method, params);
}

/// The response with `id`, skipping the event notifications before it.
json response_to(RawConnection& connection, const json& id) {
  for (;;) {
    json message = next_answer(connection);
    if (!message.contains("method") && message.value("id", json()) == id) return message;
    REQUIRE_MESSAGE(message.contains("method"), "a response to another request: " << message.dump());
  }
}

/// Sends raw bytes and returns the one answer they produce.
json round_trip(RawConnection& connection, std::string_view bytes) {
  REQUIRE(connection.send(bytes));
  return next_answer(connection);
}

void check_error(const json& response, int code, const std::string& data_code) {
  CAPTURE(response.dump());
  REQUIRE(response.contains("error"));
  CHECK(response["error"]["code"] == code);
  CHECK(response["error"]["data"]["code"] == data_code);
  CHECK_FALSE(response.contains("result"));
}

void check_parse_error(const json& response) {
  check_error(response, -32700, "parse_error");
  CHECK(response["id"].is_null());
}

/// Nothing arrives on `connection` for a while (a notification, a blank line).
void check_no_answer(RawConnection& connection) {
  const auto read = connection.read_line(300ms);
  CHECK_MESSAGE(read.status == Status::timeout, "unexpected: " << read.line);
}

/// The pinger's and a new client's view after a case: the daemon serves.
void check_still_serving() {
  auto& h = harness();
  REQUIRE_MESSAGE(h.daemon().running(), "tachyd exited:\n" << h.daemon().log_text());
  auto fresh = RawConnection::open(h.port());
  REQUIRE(fresh != nullptr);
  const json pong = round_trip(*fresh, request_line("system.ping", "after"));
  CHECK(pong["result"]["pong"] == true);
  CHECK_MESSAGE(h.pinger().errors() == 0, "well-behaved client: " << h.pinger().first_error());
  CHECK(h.pinger().worst() <= kPingerLatencyBound);
}

/// Polls `done` (every 20 ms) until it holds or `timeout` passes.
template <typename F>
bool eventually(F done, std::chrono::milliseconds timeout = 5000ms) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (done()) return true;
    std::this_thread::sleep_for(20ms);
  }
  return done();
}

json call(RawConnection& connection, const std::string& method, const json& params = nullptr) {
  REQUIRE(connection.send(request_line(method, 1, params)));
  return next_answer(connection, kAnswerTimeout, method, params);
}

std::string controller_state(RawConnection& connection) {
  return call(connection, "system.status")["result"]["state"].get<std::string>();
}

}  // namespace

TEST_CASE("hostile framing and encoding: every bad line gets its specific error") {
  auto c = connect();

  SUBCASE("malformed JSON: a truncated object is a parse error with id null") {
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":1)" "\n"));
  }
  SUBCASE("trailing garbage and two JSON texts on one line are parse errors, nothing runs") {
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":1} x)" "\n"));
    check_parse_error(
        round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":1}{"jsonrpc":"2.0","method":"system.ping","id":2})" "\n"));
  }
  SUBCASE("comments and single quotes are not JSON") {
    check_parse_error(round_trip(*c, R"(/* hi */{"jsonrpc":"2.0","method":"system.ping","id":1})" "\n"));
    check_parse_error(round_trip(*c, "{'jsonrpc':'2.0','method':'system.ping','id':1}\n"));
  }
  SUBCASE("invalid UTF-8 (0xFF, a stray continuation byte, a truncated sequence) is a parse error") {
    for (const char* bad : {"\xff", "\x80", "\xe2\x82", "\xf8\x88\x80\x80\x80"}) {
      CAPTURE(bad);
      check_parse_error(round_trip(*c, std::string(R"({"jsonrpc":"2.0","method":"system.ping","id":")") + bad + "\"}\n"));
    }
  }
  SUBCASE("overlong UTF-8 encodings of '/' and NUL are parse errors (no filter bypass by re-encoding)") {
    for (const char* overlong : {"\xc0\xaf", "\xe0\x80\xaf", "\xf0\x80\x80\xaf", "\xc0\x80"}) {
      CAPTURE(overlong);
      check_parse_error(
          round_trip(*c, std::string(R"({"jsonrpc":"2.0","method":"system.ping","id":")") + overlong + "\"}\n"));
    }
  }
  SUBCASE("UTF-16 surrogates, raw in UTF-8 or as a lone escape, are parse errors") {
    check_parse_error(round_trip(*c, "{\"jsonrpc\":\"2.0\",\"method\":\"system.ping\",\"id\":\"\xed\xa0\x80\"}\n"));
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":"\ud800"})" "\n"));
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":"\udc00x"})" "\n"));
  }
  SUBCASE("valid multi-byte UTF-8 and escaped pairs come back byte for byte") {
    const std::string id = "Gr\xc3\xbc\xc3\x9f" "e \xe6\xb8\xac\xe9\x87\x8f \xf0\x9f\x9b\xb0";
    const json answer = round_trip(*c, request_line("system.ping", id));
    CHECK(answer["id"] == id);
    CHECK(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":"\ud83d\udef0"})" "\n")["id"] ==
          "\xf0\x9f\x9b\xb0");
  }
  SUBCASE("NUL bytes inside a string, between tokens and alone are parse errors naming the byte") {
    using namespace std::string_literals;
    for (const std::string& line : {"{\"jsonrpc\":\"2.0\",\"method\":\"system.ping\",\"id\":\"a\0b\"}\n"s,
                                    "{\"jsonrpc\":\"2.0\",\"method\":\"system.ping\",\"id\":1}\0\n"s, "\0\n"s}) {
      const json answer = round_trip(*c, line);
      check_parse_error(answer);
      CHECK(answer["error"]["message"].get<std::string>().find("NUL byte") != std::string::npos);
    }
  }
  SUBCASE("deep nesting: depth 65 and 60 000 open brackets are parse errors, nothing deep is built") {
    const auto nested = [](std::size_t depth) {
      return R"({"jsonrpc":"2.0","id":1,"method":"system.ping","params":{"a":)" + std::string(depth - 2, '[') +
             std::string(depth - 2, ']') + "}}\n";
    };
    check_error(round_trip(*c, nested(64)), -32602, "invalid_params");  // depth 64 parses; "a" is unknown
    check_parse_error(round_trip(*c, nested(65)));
    check_parse_error(round_trip(*c, std::string(60000, '[') + "\n"));
    check_parse_error(round_trip(*c, std::string(30000, '{') + std::string(30000, '}') + "\n"));
  }
  SUBCASE("huge numbers: beyond a double is a parse error, finite but absurd is invalid_params naming the field") {
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","id":1,"method":"instrument.angles","params":{"x":1e400}})" "\n"));
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","id":1,"method":"system.ping","params":{"x":-1e999999}})" "\n"));
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":)" + std::string(400, '9') + "}\n"));
    const json wide = round_trip(*c, R"({"jsonrpc":"2.0","id":2,"method":"job.status","params":{"job_id":123456789012345678901234567890}})" "\n");
    check_error(wide, -32602, "invalid_params");
    CHECK(wide["error"]["data"]["errors"][0]["field"] == "params.job_id");
    const json negative = round_trip(*c, R"({"jsonrpc":"2.0","id":3,"method":"journal.list","params":{"limit":-1e300}})" "\n");
    check_error(negative, -32602, "invalid_params");
    CHECK(negative["error"]["data"]["errors"][0]["field"] == "params.limit");
  }
  SUBCASE("NaN and Infinity tokens, wherever they appear, are parse errors") {
    for (const char* token : {"NaN", "Infinity", "-Infinity", "nan", "inf", "1e", "-"}) {
      CAPTURE(token);
      check_parse_error(round_trip(*c, std::string(R"({"jsonrpc":"2.0","id":1,"method":"journal.list","params":{"limit":)") +
                                          token + "}}\n"));
      check_parse_error(round_trip(*c, std::string(R"({"jsonrpc":"2.0","method":"system.ping","id":)") + token + "}\n"));
    }
  }
  SUBCASE("a 10 MiB line answers line_too_long with the counts and the connection stays usable") {
    const std::string huge = R"({"jsonrpc":"2.0","method":"system.ping","id":1,"params":{"pad":")" +
                             std::string(10 << 20, 'x') + "\"}}";
    const long rss_before = rss_kb(harness().daemon().pid());
    const json answer = round_trip(*c, huge + "\n");
    check_error(answer, -32004, "line_too_long");
    CHECK(answer["id"].is_null());
    CHECK(answer["error"]["data"]["max_line_bytes"] == kMaxLineBytes);
    CHECK(answer["error"]["data"]["discarded_bytes"] == huge.size());
    // The framer discards what passes the limit as it streams by: nothing
    // near 10 MiB is ever held.
    CHECK(rss_kb(harness().daemon().pid()) - rss_before < 4096);
    CHECK(round_trip(*c, request_line("system.ping", 2))["result"]["pong"] == true);
  }
  SUBCASE("one byte over the line limit is too long; exactly at the limit is a line") {
    check_error(round_trip(*c, std::string(kMaxLineBytes + 1, ' ') + "x\n"), -32004, "line_too_long");
    check_parse_error(round_trip(*c, std::string(kMaxLineBytes, 'x') + "\n"));
  }
  SUBCASE("CRLF line endings are accepted, as from a terminal") {
    REQUIRE(c->send(R"({"jsonrpc":"2.0","method":"system.ping","id":1})" "\r\n"
                    R"({"jsonrpc":"2.0","method":"system.ping","id":2})" "\r\n"));
    CHECK(next_answer(*c)["id"] == 1);
    CHECK(next_answer(*c)["id"] == 2);
  }
  SUBCASE("blank and whitespace-only lines are ignored, never answered") {
    REQUIRE(c->send("\n \t\r\n\r\n   \n"));
    check_no_answer(*c);
    CHECK(round_trip(*c, request_line("system.ping", "next"))["id"] == "next");
  }
  SUBCASE("a UTF-8 byte order mark before a request is skipped, as JSON parsers may (RFC 8259 §8.1)") {
    CHECK(round_trip(*c, "\xef\xbb\xbf" + request_line("system.ping", 1))["result"]["pong"] == true);
  }
  SUBCASE("random binary garbage: every non-blank line is answered with a parse or request error") {
    std::mt19937 rng(1212);
    std::uniform_int_distribution<int> byte(0, 255);
    std::string garbage;
    for (int i = 0; i < 100000; ++i) garbage.push_back(static_cast<char>(byte(rng)));
    garbage += '\n';
    std::size_t expected = 0;
    for (std::size_t start = 0, end; (end = garbage.find('\n', start)) != std::string::npos; start = end + 1) {
      if (garbage.substr(start, end - start).find_first_not_of(" \t\r") != std::string::npos) ++expected;
    }
    REQUIRE(c->send(garbage));
    for (std::size_t i = 0; i < expected; ++i) {
      const json answer = next_answer(*c);
      const int code = answer["error"]["code"].get<int>();
      CHECK((code == -32700 || code == -32600));
    }
    CHECK(round_trip(*c, request_line("system.ping", "after garbage"))["result"]["pong"] == true);
  }
  check_still_serving();
}

TEST_CASE("hostile JSON-RPC envelopes: invalid requests say what is wrong") {
  auto c = connect();

  SUBCASE("wrong jsonrpc version, as a string or a number, is invalid_request echoing the id") {
    const json old = round_trip(*c, R"({"jsonrpc":"1.0","method":"system.ping","id":5})" "\n");
    check_error(old, -32600, "invalid_request");
    CHECK(old["id"] == 5);
    check_error(round_trip(*c, R"({"jsonrpc":2.0,"method":"system.ping","id":5})" "\n"), -32600, "invalid_request");
  }
  SUBCASE("a missing jsonrpc or method member is invalid_request") {
    check_error(round_trip(*c, R"({"method":"system.ping","id":5})" "\n"), -32600, "invalid_request");
    check_error(round_trip(*c, R"({"jsonrpc":"2.0","id":5})" "\n"), -32600, "invalid_request");
  }
  SUBCASE("a method that is not a string is invalid_request") {
    for (const char* method : {"5", "null", "[\"system.ping\"]", "{\"name\":\"system.ping\"}", "true"}) {
      CAPTURE(method);
      check_error(round_trip(*c, std::string(R"({"jsonrpc":"2.0","id":5,"method":)") + method + "}\n"), -32600,
                  "invalid_request");
    }
  }
  SUBCASE("id null is a request and is answered with id null") {
    const json answer = round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":null})" "\n");
    CHECK(answer["id"].is_null());
    CHECK(answer["result"]["pong"] == true);
  }
  SUBCASE("an id that is an object, an array or a boolean is invalid_request with id null") {
    for (const char* id : {R"({"a":1})", "[1]", "true"}) {
      CAPTURE(id);
      const json answer = round_trip(*c, std::string(R"({"jsonrpc":"2.0","method":"system.ping","id":)") + id + "}\n");
      check_error(answer, -32600, "invalid_request");
      CHECK(answer["id"].is_null());
    }
  }
  SUBCASE("float, negative and 64-bit ids are echoed exactly") {
    CHECK(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":1.5})" "\n")["id"] == 1.5);
    CHECK(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":-7})" "\n")["id"] == -7);
    CHECK(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":18446744073709551615})" "\n")["id"] ==
          18446744073709551615ULL);
  }
  SUBCASE("params that are neither object nor array are invalid_request; an array is invalid_params") {
    check_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","params":"x","id":5})" "\n"), -32600,
                "invalid_request");
    check_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","params":7,"id":5})" "\n"), -32600,
                "invalid_request");
    const json positional = round_trip(*c, R"({"jsonrpc":"2.0","method":"journal.list","params":[0,10],"id":5})" "\n");
    check_error(positional, -32602, "invalid_params");
    CHECK(positional["error"]["data"]["errors"][0]["field"] == "params");
  }
  SUBCASE("a param of the wrong type is invalid_params naming the field and the type") {
    const json answer = call(*c, "journal.list", {{"limit", "10"}});
    check_error(answer, -32602, "invalid_params");
    CHECK(answer["error"]["data"]["errors"][0]["field"] == "params.limit");
    CHECK(answer["error"]["data"]["errors"][0]["reason"] == "expected an integer, got string");
    check_error(call(*c, "events.subscribe", {{"topics", "angles"}}), -32602, "invalid_params");
  }
  SUBCASE("unknown params are refused by name, never ignored") {
    const json answer = call(*c, "system.ping", {{"verbose", true}});
    check_error(answer, -32602, "invalid_params");
    CHECK(answer["error"]["data"]["errors"][0]["field"] == "params.verbose");
    CHECK(answer["error"]["data"]["errors"][0]["reason"] == "unknown parameter");
  }
  SUBCASE("an unknown member of the request object (a typo such as param) is invalid_request") {
    check_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","param":{},"id":5})" "\n"), -32600,
                "invalid_request");
  }
  SUBCASE("duplicate member names are a parse error: no last-one-wins method or id smuggling") {
    // Before this was refused, the second "method" silently won: a proxy or
    // log reading the first saw a harmless ping where a move ran.
    const json smuggled =
        round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","method":"instrument.laser","id":3})" "\n");
    check_parse_error(smuggled);
    CHECK(smuggled["error"]["message"].get<std::string>().find("duplicate member") != std::string::npos);
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"system.ping","id":1,"id":2})" "\n"));
    check_parse_error(round_trip(*c, R"({"jsonrpc":"2.0","method":"journal.list","params":{"limit":1,"limit":2},"id":1})" "\n"));
  }
  SUBCASE("a 60 000-byte method name is method_not_found with the name cut short in the message") {
    const json answer = round_trip(*c, request_line(std::string(60000, 'm'), 9));
    check_error(answer, -32601, "method_not_found");
    CHECK(answer["id"] == 9);
    CHECK(answer["error"]["message"].get<std::string>().size() < 200);
  }
  SUBCASE("control characters and NUL escapes in a method name are echoed escaped on one line") {
    const json answer = round_trip(*c, R"({"jsonrpc":"2.0","method":"x\u0000y\n\u001b[2J","id":4})" "\n");
    check_error(answer, -32601, "method_not_found");
    check_no_answer(*c);  // the escaped newline did not split the answer
  }
  SUBCASE("unknown methods, reserved rpc.* names included, are method_not_found") {
    check_error(call(*c, "system.shutdown"), -32601, "method_not_found");
    check_error(call(*c, "rpc.discover"), -32601, "method_not_found");
    check_error(call(*c, ""), -32601, "method_not_found");
  }
  SUBCASE("a notification of an unknown or failing method gets no answer at all") {
    REQUIRE(c->send(notification_line("no.such.method") + notification_line("instrument.move")));
    check_no_answer(*c);
  }
  SUBCASE("JSON texts that are not objects (number, string, null, boolean) are invalid_request") {
    for (const char* text : {"42", "\"system.ping\"", "null", "true"}) {
      CAPTURE(text);
      const json answer = round_trip(*c, std::string(text) + "\n");
      check_error(answer, -32600, "invalid_request");
      CHECK(answer["id"].is_null());
    }
  }
  check_still_serving();
}

TEST_CASE("hostile batches: bounded in members and line length and reply size") {
  auto c = connect();

  SUBCASE("an empty batch is a single invalid_request, not an array") {
    const json answer = round_trip(*c, "[]\n");
    CHECK(answer.is_object());
    check_error(answer, -32600, "invalid_request");
  }
  SUBCASE("a batch of notifications only is answered with nothing") {
    REQUIRE(c->send("[" + json{{"jsonrpc", "2.0"}, {"method", "system.ping"}}.dump() + "," +
                    json{{"jsonrpc", "2.0"}, {"method", "no.such"}}.dump() + "]\n"));
    check_no_answer(*c);
    CHECK(round_trip(*c, request_line("system.ping", "after"))["id"] == "after");
  }
  SUBCASE("a batch of non-objects answers one invalid_request per member; a nested batch is no sub-batch") {
    const json answer = round_trip(*c, "[1,\"x\",null]\n");
    REQUIRE(answer.is_array());
    REQUIRE(answer.size() == 3);
    for (const auto& member : answer) check_error(member, -32600, "invalid_request");
    const json nested = round_trip(*c, "[[" + json{{"jsonrpc", "2.0"}, {"method", "system.ping"}, {"id", 1}}.dump() + "]]\n");
    REQUIRE(nested.is_array());
    REQUIRE(nested.size() == 1);
    check_error(nested[0], -32600, "invalid_request");
  }
  SUBCASE("a mixed batch answers every member with an id, in order, and skips notifications") {
    const std::string line = "[" + json{{"jsonrpc", "2.0"}, {"method", "system.ping"}, {"id", "a"}}.dump() + "," +
                             json{{"jsonrpc", "2.0"}, {"method", "system.ping"}}.dump() + ",{\"jsonrpc\":\"1.0\",\"method\":\"x\",\"id\":\"b\"}," +
                             json{{"jsonrpc", "2.0"}, {"method", "no.such"}, {"id", "c"}}.dump() + "]\n";
    const json answer = round_trip(*c, line);
    REQUIRE(answer.size() == 3);
    CHECK(answer[0]["id"] == "a");
    CHECK(answer[0]["result"]["pong"] == true);
    check_error(answer[1], -32600, "invalid_request");
    check_error(answer[2], -32601, "method_not_found");
  }
  const auto ping_batch = [](int members) { return batch_line("system.ping", members); };
  SUBCASE("a batch of 1000 pings (the limit) is answered with 1000 results in order") {
    const json answer = round_trip(*c, ping_batch(1000));
    REQUIRE(answer.is_array());
    REQUIRE(answer.size() == 1000);
    for (int i = 0; i < 1000; ++i) CHECK(answer[i]["id"] == i);
  }
  SUBCASE("a batch of 1001 members is one invalid_request naming the limit") {
    const json answer = round_trip(*c, ping_batch(1001));
    check_error(answer, -32600, "invalid_request");
    CHECK(answer["error"]["message"].get<std::string>().find("1000") != std::string::npos);
  }
  SUBCASE("a batch of 10 000 requests does not fit a line: line_too_long, nothing runs, the connection stays") {
    const std::string line = ping_batch(10000);
    REQUIRE(line.size() > kMaxLineBytes);
    const json answer = round_trip(*c, line);
    check_error(answer, -32004, "line_too_long");
    CHECK(answer["error"]["data"]["discarded_bytes"] == line.size() - 1);
    check_no_answer(*c);
  }
  SUBCASE("10 000 requests pipelined in one write: each id answered exactly once, a result or too_many_requests") {
    std::string lines;
    for (int i = 0; i < 10000; ++i) lines += request_line("system.ping", i);
    REQUIRE(c->send(lines));
    std::vector<int> answered(10000, 0);
    int results = 0;
    int refused = 0;
    for (int i = 0; i < 10000; ++i) {
      const json answer = next_answer(*c);
      const int id = answer["id"].get<int>();
      REQUIRE((id >= 0 && id < 10000));
      ++answered[id];
      if (answer.contains("result")) {
        ++results;
      } else {
        check_error(answer, -32006, "too_many_requests");
        ++refused;
      }
    }
    CHECK(std::all_of(answered.begin(), answered.end(), [](int n) { return n == 1; }));
    MESSAGE("10 000 pipelined pings: " << results << " results, " << refused << " too_many_requests");
    CHECK(results >= 32);  // at least one full window of 32 in flight ran
  }
  SUBCASE("a batch whose reply outgrows the 4 MiB output queue closes the connection without holding it all") {
    // 1000 system.methods members would make a reply of several MiB. The
    // daemon stops running members once the reply passes the queue limit and
    // closes, as for any response that cannot fit; its memory stays bounded.
    const std::string line = batch_line("system.methods", 1000);
    REQUIRE(line.size() <= kMaxLineBytes);
    const long rss_before = rss_kb(harness().daemon().pid());
    REQUIRE(c->send(line));
    CHECK(c->wait_closed(10000ms));
    const long growth_kb = rss_kb(harness().daemon().pid()) - rss_before;
    MESSAGE("tachyd RSS growth after the oversized batch reply: " << growth_kb << " kB");
    if (kRssIsMeaningful) CHECK(growth_kb < kRssGrowthBoundKb);
  }
  check_still_serving();
}

TEST_CASE("hostile use of control and the instrument: only the controller moves and anyone may stop") {
  auto c = connect();

  SUBCASE("moving without control is not_controller") {
    check_error(call(*c, "instrument.move", {{"hz", 1.0}, {"v", 1.5}}), -32002, "not_controller");
  }
  SUBCASE("the laser without control is not_controller") {
    check_error(call(*c, "instrument.laser", {{"on", true}}), -32002, "not_controller");
  }
  SUBCASE("measuring without control is not_controller") {
    check_error(call(*c, "instrument.measure"), -32002, "not_controller");
  }
  SUBCASE("scans, job.cancel and fault injection without control are not_controller, checked before params") {
    check_error(call(*c, "scan.circle", {{"radius_rad", 0.05}, {"points", 4}}), -32002, "not_controller");
    check_error(call(*c, "job.cancel", {{"job_id", 1}}), -32002, "not_controller");
    check_error(call(*c, "sim.fault", {{"bogus", true}}), -32002, "not_controller");
  }
  SUBCASE("control held by another client is refused, and free again once the holder vanishes") {
    auto holder = connect();
    CHECK(call(*holder, "control.acquire")["result"]["controller"] == true);
    check_error(call(*c, "control.acquire"), -32002, "not_controller");
    check_error(call(*c, "instrument.laser", {{"on", true}}), -32002, "not_controller");
    holder->reset();
    CHECK(eventually([&] { return call(*c, "control.acquire").contains("result"); }));
    call(*c, "control.release");
  }
  SUBCASE("requests during instrument.stop: the move is cancelled, every request gets its own answer") {
    auto mover = connect();
    REQUIRE(call(*mover, "control.acquire")["result"]["controller"] == true);
    const double hz = call(*mover, "instrument.angles")["result"]["hz"].get<double>();
    const double target = std::fmod(hz + 3.0, 2.0 * std::numbers::pi);
    REQUIRE(mover->send(request_line("instrument.move", "move", {{"hz", target}, {"v", 1.5}})));
    auto other = connect();
    REQUIRE(eventually([&] { return controller_state(*other) == "moving"; }, 2000ms));
    auto third = connect();
    // Stop, then a read, a move without control and a status query, all at once.
    REQUIRE(other->send(request_line("instrument.stop", "stop") + request_line("instrument.angles", "angles") +
                        request_line("instrument.move", "move", {{"hz", 0.0}, {"v", 1.5}}) +
                        request_line("system.status", "status")));
    REQUIRE(third->send(request_line("instrument.stop", "stop 2")));
    std::map<std::string, json> answers;
    for (int i = 0; i < 4; ++i) {
      const json answer = next_answer(*other);
      answers[answer["id"].get<std::string>()] = answer;
    }
    // The stop's answer reports the state when it was sent: the queued read may already run.
    CHECK(answers["stop"]["result"]["cancelled_queued_jobs"].is_array());
    // The read waits for the first stop to finish, then runs; the second
    // client's stop may land while it runs and cancel it. Either is specific.
    const json& angles = answers["angles"];
    if (angles.contains("error")) {
      check_error(angles, -32016, "cancelled");
    } else {
      CHECK(angles["result"].contains("hz"));
    }
    check_error(answers["move"], -32002, "not_controller");
    CHECK(answers["status"].contains("result"));
    CHECK(next_answer(*third)["result"]["cancelled_queued_jobs"].is_array());
    const json cancelled = next_answer(*mover);
    CHECK(cancelled["id"] == "move");
    check_error(cancelled, -32016, "cancelled");
    CHECK(eventually([&] { return controller_state(*other) == "idle"; }));
    call(*mover, "control.release");
  }
  check_still_serving();
}

TEST_CASE("hostile tokens: a daemon with --token-file refuses everything until system.auth") {
  harness();  // the pinger runs on the open daemon meanwhile
  const fs::path dir = fs::temp_directory_path() / ("tachy-hostile-token-" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string token = "k3Y-9f2c1d7e5a";
  std::ofstream(dir / "token") << token << "\n";
  TachydProcess guarded(TACHY_TACHYD_PATH,
                        {"--hal", "sim", "--listen", "127.0.0.1:0", "--journal", dir.string(), "--token-file",
                         (dir / "token").string()},
                        dir / "tachyd.log");
  const auto port = guarded.wait_for_port(20s);
  REQUIRE_MESSAGE(port.has_value(), guarded.log_text());
  auto c = RawConnection::open(*port);
  REQUIRE(c != nullptr);

  SUBCASE("before auth: reads, control and motion all answer unauthorized; auth is checked before control") {
    for (const char* method : {"system.ping", "instrument.angles", "control.acquire", "instrument.move",
                               "instrument.laser", "journal.list", "events.subscribe"}) {
      CAPTURE(method);
      check_error(round_trip(*c, request_line(method, 1)), -32003, "unauthorized");
    }
    CHECK(round_trip(*c, request_line("system.version", 2))["result"]["protocol"] == 1);
  }
  SUBCASE("a wrong token, an empty one, a near miss and a 60 000-byte one are unauthorized") {
    for (const std::string& wrong : {std::string("wrong"), std::string(), token + " ", token.substr(0, token.size() - 1),
                                    std::string(60000, 'k')}) {
      check_error(round_trip(*c, request_line("system.auth", 1, {{"token", wrong}})), -32003, "unauthorized");
    }
    check_error(round_trip(*c, request_line("system.ping", 2)), -32003, "unauthorized");
  }
  SUBCASE("a token of the wrong type is invalid_params; a missing one too") {
    check_error(round_trip(*c, request_line("system.auth", 1, {{"token", 12345}})), -32602, "invalid_params");
    check_error(round_trip(*c, request_line("system.auth", 1, json::object())), -32602, "invalid_params");
  }
  SUBCASE("500 guesses in a row are each refused; the right token then works (no lockout, as documented)") {
    std::string guesses;
    for (int i = 0; i < 500; ++i) guesses += request_line("system.auth", i, {{"token", "guess-" + std::to_string(i)}});
    REQUIRE(c->send(guesses));
    for (int i = 0; i < 500; ++i) {
      const json answer = next_answer(*c);
      const int code = answer["error"]["code"].get<int>();
      CHECK((code == -32003 || code == -32006));  // refused, or over the in-flight limit
    }
    CHECK(round_trip(*c, request_line("system.auth", "right", {{"token", token}}))["result"]["authenticated"] == true);
    CHECK(round_trip(*c, request_line("system.ping", 3))["result"]["pong"] == true);
    auto second = RawConnection::open(*port);
    REQUIRE(second != nullptr);
    check_error(round_trip(*second, request_line("system.ping", 1)), -32003, "unauthorized");  // per connection
  }
  CHECK(guarded.running());
  guarded.kill_now();
  fs::remove_all(dir);
  check_still_serving();
}

TEST_CASE("hostile connections: silent and slow and vanishing and flooding and non-reading clients") {
  harness();

  SUBCASE("half-open: a connection that never sends a byte is closed after the idle timeout") {
    auto c = connect();
    const auto start = std::chrono::steady_clock::now();
    CHECK(c->wait_closed(std::chrono::seconds(kIdleTimeoutS + 6)));
    const auto elapsed = std::chrono::steady_clock::now() - start;
    CHECK(elapsed >= std::chrono::milliseconds(kIdleTimeoutS * 1000 - 100));
  }
  SUBCASE("half-open mid-line: a partial request and then silence is closed after the idle timeout, unanswered") {
    auto c = connect();
    REQUIRE(c->send(R"({"jsonrpc":"2.0","method":"system.pi)"));
    const auto read = c->read_line(std::chrono::seconds(kIdleTimeoutS + 6));
    CHECK(read.status == Status::closed);
    CHECK(read.line.empty());
  }
  SUBCASE("half-close: a last line without newline, then shutdown(SHUT_WR), is answered and then closed") {
    auto c = connect();
    REQUIRE(c->send(request_line("system.ping", 1) + R"({"jsonrpc":"2.0","method":"system.ping","id":2})"));
    c->shutdown_send();
    CHECK(next_answer(*c)["id"] == 1);
    CHECK(next_answer(*c)["id"] == 2);
    CHECK(c->wait_closed(5000ms));
  }
  SUBCASE("slowloris: a byte a second keeps the line alive past the idle timeout; silence then closes it") {
    auto c = connect();
    const std::string line = request_line("system.ping", "slow");
    const std::size_t trickled = kIdleTimeoutS + 2;  // seconds of trickling, longer than the idle timeout
    for (std::size_t i = 0; i < trickled; ++i) {
      REQUIRE(c->send(line.substr(i, 1)));
      std::this_thread::sleep_for(1s);
    }
    const json answer = round_trip(*c, line.substr(trickled));
    CHECK(answer["id"] == "slow");
    REQUIRE(c->send(line.substr(0, 5)));
    const auto start = std::chrono::steady_clock::now();
    CHECK(c->wait_closed(std::chrono::seconds(kIdleTimeoutS + 6)));
    CHECK(std::chrono::steady_clock::now() - start >= std::chrono::milliseconds(kIdleTimeoutS * 1000 - 100));
  }
  SUBCASE("a connection flood above the cap: the excess is told too_many_clients or closed, the served carry on") {
    std::vector<std::unique_ptr<RawConnection>> flood;
    for (unsigned i = 0; i < kMaxClients + 24; ++i) {
      auto connection = RawConnection::open(harness().port());
      REQUIRE(connection != nullptr);  // the kernel accepts; the daemon decides
      flood.push_back(std::move(connection));
    }
    int served = 0;
    int told = 0;
    int closed_silently = 0;
    for (auto& connection : flood) {
      REQUIRE(connection->send(request_line("system.ping", "flood")));
      const auto read = connection->read_line(kAnswerTimeout);
      REQUIRE(read.status != Status::timeout);
      if (read.status == Status::closed) {
        ++closed_silently;
        continue;
      }
      const json answer = checked_line(read.line, "system.ping");
      if (answer.contains("result")) {
        ++served;
      } else {
        check_error(answer, -32005, "too_many_clients");
        CHECK(connection->wait_closed(5000ms));
        ++told;
      }
    }
    MESSAGE("flood of " << flood.size() << ": " << served << " served, " << told << " told too_many_clients, "
                        << closed_silently << " closed at once");
    CHECK(served >= 1);
    CHECK(served <= static_cast<int>(kMaxClients) - 1);  // the pinger holds one slot
    CHECK(told >= 1);
    flood.clear();
    // The slots come back once the flood is gone.
    CHECK(eventually([] {
      auto again = RawConnection::open(harness().port());
      if (!again || !again->send(request_line("system.ping", 1))) return false;
      const auto read = again->read_line(kAnswerTimeout);
      return read.status == Status::line && checked_line(read.line, "system.ping").contains("result");
    }));
  }
  SUBCASE("a client that vanishes (TCP reset) mid-request: control is released and the machine returns to idle") {
    auto mover = connect();
    REQUIRE(call(*mover, "control.acquire")["result"]["controller"] == true);
    const double hz = call(*mover, "instrument.angles")["result"]["hz"].get<double>();
    REQUIRE(mover->send(request_line("instrument.move", 2, {{"hz", std::fmod(hz + 2.0, 2.0 * std::numbers::pi)}, {"v", 1.4}}) +
                        request_line("instrument.measure", 3)));
    mover->reset();
    auto survivor = connect();
    CHECK(eventually([&] { return call(*survivor, "control.acquire").contains("result"); }));
    CHECK(eventually([&] { return controller_state(*survivor) == "idle"; }, 10000ms));
    call(*survivor, "control.release");
  }
  SUBCASE("a client that vanishes mid-job: the job it started runs to its end, as documented") {
    auto starter = connect();
    REQUIRE(call(*starter, "control.acquire")["result"]["controller"] == true);
    const json started = call(*starter, "scan.circle", {{"radius_rad", 0.05}, {"points", 4}, {"center_hz", 0.3}, {"center_v", 1.5}});
    REQUIRE(started.contains("result"));
    const auto job_id = started["result"]["job_id"].get<std::uint64_t>();
    starter->reset();
    auto watcher = connect();
    std::string state;
    CHECK(eventually(
        [&] {
          state = call(*watcher, "job.status", {{"job_id", job_id}})["result"]["state"].get<std::string>();
          return state != "queued" && state != "running";
        },
        20000ms));
    CHECK(state == "done");
    CHECK(eventually([&] { return controller_state(*watcher) == "idle"; }));
  }
  SUBCASE("a subscriber that never reads: kept past the idle timeout, events bounded, served again when it reads") {
    auto subscriber = RawConnection::open(harness().port(), 4096);
    REQUIRE(subscriber != nullptr);
    REQUIRE(subscriber->send(request_line(
        "events.subscribe", 1, {{"topics", {"angles", "state", "progress", "measurements"}}, {"rate_hz", 50}})));
    const json subscribed = response_to(*subscriber, 1);
    REQUIRE_MESSAGE(subscribed.contains("result"), subscribed.dump());
    const long rss_before = rss_kb(harness().daemon().pid());
    std::this_thread::sleep_for(std::chrono::seconds(kIdleTimeoutS + 1));  // not reading, past the idle timeout
    const long growth_kb = rss_kb(harness().daemon().pid()) - rss_before;
    MESSAGE("tachyd RSS growth for a subscriber that does not read: " << growth_kb << " kB");
    if (kRssIsMeaningful) CHECK(growth_kb < kIdleSubscriberGrowthBoundKb);
    int angles = 0;
    for (int i = 0; i < 20; ++i) {
      const json event = next_answer(*subscriber);
      if (event["method"] == "event.angles") ++angles;
    }
    CHECK(angles > 0);
    REQUIRE(subscriber->send(request_line("system.ping", "awake")));
    CHECK(response_to(*subscriber, "awake")["result"]["pong"] == true);
  }
  SUBCASE("a client that stops reading its responses is closed once 4 MiB are held for it") {
    auto reader = RawConnection::open(harness().port(), 4096);
    REQUIRE(reader != nullptr);
    const std::string batch = batch_line("system.methods", 200);
    const long rss_before = rss_kb(harness().daemon().pid());
    bool sent_all = true;
    for (int i = 0; i < 40 && sent_all; ++i) sent_all = reader->send(batch);
    CHECK(reader->wait_closed(kQueueFillTimeout));
    const long growth_kb = rss_kb(harness().daemon().pid()) - rss_before;
    MESSAGE("tachyd RSS growth for a client that stopped reading: " << growth_kb << " kB");
    if (kRssIsMeaningful) CHECK(growth_kb < kRssGrowthBoundKb);
  }
  check_still_serving();
}

TEST_CASE("the schema check of these tests names the request and the JSON pointer of what breaks the document") {
  auto c = connect();
  const json pong = call(*c, "system.ping");
  const auto& schema = harness().schema();
  CHECK(tachy::testing::daemon_line_violations(schema, "system.ping", nullptr, pong).empty());
  json broken = pong;
  broken["result"]["pong"] = "yes";
  const std::string report = tachy::testing::daemon_line_violations(schema, "system.ping", nullptr, broken);
  CHECK(report.find("answering system.ping") != std::string::npos);
  CHECK(report.find("/result/pong") != std::string::npos);
  // An answer whose request is not known is still held to the response shape,
  // and a batch is checked member by member.
  const json batch = round_trip(*c, batch_line("system.ping", 2));
  REQUIRE(batch.is_array());
  json bad_batch = batch;
  bad_batch[1]["jsonrpc"] = "1.0";
  CHECK(tachy::testing::daemon_line_violations(schema, {}, nullptr, bad_batch).find("/1") != std::string::npos);
  json bad_error = call(*c, "no.such.method");
  REQUIRE(bad_error.contains("error"));
  bad_error["error"]["data"]["code"] = "not_a_code";
  CHECK_FALSE(tachy::testing::daemon_line_violations(schema, {}, nullptr, bad_error).empty());
  check_still_serving();
}
