// SPDX-License-Identifier: Apache-2.0
// tachyd's HTTP port against the real binary: `tachyd --hal sim --http` on
// loopback with a token, driven over the WebSocket /rpc (Beast's client) and
// over raw sockets. The WebSocket carries the TCP port's JSON-RPC: the same
// auth, the same control lease (shared with TCP clients), the same limits.
// Every message the daemon sends is checked against its system.schema
// document. After every hostile case a TCP client and a WebSocket client must
// still be served.
//
// The daemon runs with --idle-timeout 2 (silent clients are closed within
// seconds; the HTTP request deadline is then 2 s too), --max-clients 4 (few
// sockets make "too many") and --time-scale 4.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon_schema.hpp"
#include "raw_connection.hpp"
#include "tachyd_process.hpp"
#include "websocket_client.hpp"

namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using nlohmann::json;
using tachy::testing::RawConnection;
using tachy::testing::TachydProcess;
using tachy::testing::WebSocketClient;
using WsStatus = WebSocketClient::Status;

constexpr unsigned kMaxClients = 4;
constexpr std::size_t kMaxMessageBytes = 65536;
constexpr auto kAnswerTimeout = 5000ms;
const std::string kToken = "ws-test-token";

std::string request_text(const std::string& method, const json& id = 1, const json& params = nullptr) {
  json request{{"jsonrpc", "2.0"}, {"method", method}, {"id", id}};
  if (!params.is_null()) request["params"] = params;
  return request.dump();
}

class Harness {
 public:
  Harness() : dir_(fs::temp_directory_path() / ("tachy-websocket-" + std::to_string(getpid()))), daemon_(start(dir_)) {
    const auto port = daemon_.wait_for_port(20s);
    const auto http_port = daemon_.wait_for_http_port(20s);
    if (!port || !http_port) FAIL("tachyd did not start:\n" << daemon_.log_text());
    port_ = *port;
    http_port_ = *http_port;
    auto tcp = RawConnection::open(port_);
    REQUIRE(tcp != nullptr);
    REQUIRE(tcp->send(request_text("system.auth", 1, {{"token", kToken}}) + "\n"));
    REQUIRE(tcp->read_line(kAnswerTimeout).status == RawConnection::Status::line);
    REQUIRE(tcp->send(request_text("system.schema", 2) + "\n"));
    const auto answer = tcp->read_line(20s);
    REQUIRE(answer.status == RawConnection::Status::line);
    const json response = json::parse(answer.line, nullptr, false);
    REQUIRE_MESSAGE(response.contains("result"), "system.schema: " << answer.line.substr(0, 300));
    schema_ = response["result"];
  }
  ~Harness() {
    daemon_.kill_now();
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  std::uint16_t port() const { return port_; }
  std::uint16_t http_port() const { return http_port_; }
  const json& schema() const { return schema_; }
  TachydProcess& daemon() { return daemon_; }

 private:
  static TachydProcess start(const fs::path& dir) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    std::ofstream(dir / "token") << kToken << "\n";
    return TachydProcess(TACHY_TACHYD_PATH,
                         {"--hal", "sim", "--listen", "127.0.0.1:0", "--http", "127.0.0.1:0", "--journal",
                          (dir / "journal").string(), "--token-file", (dir / "token").string(), "--time-scale", "4",
                          "--idle-timeout", "2", "--max-clients", std::to_string(kMaxClients)},
                         dir / "tachyd.log");
  }

  fs::path dir_;
  TachydProcess daemon_;
  std::uint16_t port_ = 0;
  std::uint16_t http_port_ = 0;
  json schema_;
};

Harness& harness() {
  static Harness instance;
  return instance;
}

/// A message the daemon sent, parsed and checked against its protocol document.
json checked(const std::string& text, std::string_view method = {}, const json& params = nullptr) {
  auto [message, broken] = tachy::testing::parse_daemon_text(harness().schema(), text, method, params);
  REQUIRE_MESSAGE(broken.empty(), broken);
  return message;
}

std::unique_ptr<WebSocketClient> open_websocket() {
  auto client = WebSocketClient::open(harness().http_port());
  REQUIRE(client != nullptr);
  return client;
}

/// The next message on `client`, checked; fails the case on a timeout or close.
json next_message(WebSocketClient& client, std::string_view method = {}, const json& params = nullptr) {
  const auto read = client.read(kAnswerTimeout);
  REQUIRE_MESSAGE(read.status == WsStatus::message,
                  (read.status == WsStatus::timeout ? "no message in time"
                                                    : "closed with code " + std::to_string(read.close_code)));
  return checked(read.text, method, params);
}

/// Calls `method` and returns its response, skipping the events before it.
json call(WebSocketClient& client, const std::string& method, const json& id, const json& params = nullptr) {
  REQUIRE(client.send(request_text(method, id, params)));
  for (;;) {
    json message = next_message(client, method, params);
    if (!message.contains("method") && message.value("id", json()) == id) return message;
    REQUIRE_MESSAGE(message.contains("method"), "a response to another request: " << message.dump());
  }
}

std::unique_ptr<WebSocketClient> authenticated_websocket() {
  auto client = open_websocket();
  const json auth = call(*client, "system.auth", "auth", {{"token", kToken}});
  REQUIRE_MESSAGE(auth.contains("result"), auth.dump());
  return client;
}

void check_error(const json& response, int code, const std::string& data_code) {
  CAPTURE(response.dump());
  REQUIRE(response.contains("error"));
  CHECK(response["error"]["code"] == code);
  CHECK(response["error"]["data"]["code"] == data_code);
}

/// A TCP connection the daemon admits. Clients a case has just closed free
/// their slots once the daemon has read their close, which can come after
/// the next connection: a refusal (too_many_clients, sent before any
/// request) is retried for a while.
std::unique_ptr<RawConnection> admitted_tcp_connection() {
  const auto deadline = std::chrono::steady_clock::now() + kAnswerTimeout;
  while (true) {
    auto tcp = RawConnection::open(harness().port());
    REQUIRE(tcp != nullptr);
    const auto refusal = tcp->read_line(100ms);
    if (refusal.status != RawConnection::Status::line || std::chrono::steady_clock::now() > deadline) return tcp;
    check_error(checked(refusal.line), -32005, "too_many_clients");
    std::this_thread::sleep_for(50ms);
  }
}

/// The daemon still runs and serves a fresh TCP client and a fresh WebSocket client.
void check_daemon_unaffected() {
  REQUIRE(harness().daemon().running());
  auto tcp = admitted_tcp_connection();
  // One after the other: an immediate method piped behind system.auth may
  // be admitted before the token is checked (PROTOCOL.md §2.2).
  for (const auto& method : {"system.auth", "system.status"}) {
    const json params = std::string_view(method) == "system.auth" ? json{{"token", kToken}} : json();
    REQUIRE(tcp->send(request_text(method, 1, params) + "\n"));
    const auto line = tcp->read_line(kAnswerTimeout);
    REQUIRE(line.status == RawConnection::Status::line);
    const json message = checked(line.line, method, params);
    CHECK_MESSAGE(message.contains("result"), message.dump());
  }
  auto ws = authenticated_websocket();
  const json pong = call(*ws, "system.ping", 7);
  CHECK(pong["result"] == json{{"pong", true}});
}

/// How the daemon ends `client`'s connection (skipping messages before it).
WebSocketClient::Read closing_of(WebSocketClient& client, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    const auto left =
        std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now());
    auto read = client.read(std::max(left, 1ms));
    if (read.status != WsStatus::message) return read;
  }
}

/// Sends a raw HTTP request and returns everything the daemon answers until it closes.
std::string http_exchange(std::string_view request, std::chrono::milliseconds timeout = kAnswerTimeout) {
  auto connection = RawConnection::open(harness().http_port());
  REQUIRE(connection != nullptr);
  REQUIRE(connection->send(request));
  std::string all;
  for (;;) {
    const auto read = connection->read_line(timeout);
    if (read.status == RawConnection::Status::line) {
      all += read.line + "\n";
      continue;
    }
    all += read.line;
    REQUIRE_MESSAGE(read.status == RawConnection::Status::closed, "the daemon did not close: " << all);
    return all;
  }
}

std::string status_line(const std::string& answer) { return answer.substr(0, answer.find('\r')); }

std::string file_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

}  // namespace

TEST_CASE("WebSocket clients: the token, the control lease shared with TCP, a job and its events") {
  auto ws = open_websocket();
  check_error(call(*ws, "system.ping", 1), -32003, "unauthorized");
  CHECK(call(*ws, "system.version", 2)["result"]["protocol"] == 1);
  check_error(call(*ws, "system.auth", 3, {{"token", "wrong"}}), -32003, "unauthorized");
  CHECK(call(*ws, "system.auth", 4, {{"token", kToken}})["result"]["authenticated"] == true);
  CHECK(call(*ws, "control.acquire", 5)["result"]["controller"] == true);

  // A TCP client meets the WebSocket client's control.
  auto tcp = RawConnection::open(harness().port());
  REQUIRE(tcp != nullptr);
  REQUIRE(tcp->send(request_text("system.auth", 1, {{"token", kToken}}) + "\n"));
  REQUIRE(tcp->read_line(kAnswerTimeout).status == RawConnection::Status::line);
  REQUIRE(tcp->send(request_text("control.acquire", 2) + "\n"));
  const auto refused = tcp->read_line(kAnswerTimeout);
  REQUIRE(refused.status == RawConnection::Status::line);
  check_error(checked(refused.line, "control.acquire"), -32002, "not_controller");

  // A job, its progress events and its result, all over the WebSocket.
  const json subscribed = call(*ws, "events.subscribe", 6, {{"topics", {"progress", "state"}}});
  CHECK(subscribed["result"]["topics"].size() == 2);
  const json targets = json::array({{{"hz", 0.6}, {"v", 1.4}}, {{"hz", 0.4}, {"v", 1.5}}});
  const json started = call(*ws, "scan.points", 7, {{"targets", targets}});
  REQUIRE_MESSAGE(started.contains("result"), started.dump());
  const auto job_id = started["result"]["job_id"];
  bool done = false;
  int progress_events = 0;
  while (!done) {
    const json message = next_message(*ws);
    if (message.value("method", "") == "event.progress" && message["params"]["job_id"] == job_id) {
      ++progress_events;
      done = message["params"]["state"] == "done";
    }
  }
  CHECK(progress_events >= 2);
  const json result = call(*ws, "job.result", 8, {{"job_id", job_id}});
  REQUIRE_MESSAGE(result.contains("result"), result.dump());
  CHECK(result["result"]["state"] == "done");
  CHECK(result["result"]["points"].size() == 2);

  // Closing the WebSocket releases control: the TCP client may take it.
  ws.reset();
  bool acquired = false;
  for (int attempt = 0; attempt < 50 && !acquired; ++attempt) {
    REQUIRE(tcp->send(request_text("control.acquire", 10 + attempt) + "\n"));
    const auto answer = tcp->read_line(kAnswerTimeout);
    REQUIRE(answer.status == RawConnection::Status::line);
    acquired = checked(answer.line, "control.acquire").contains("result");
    if (!acquired) std::this_thread::sleep_for(20ms);
  }
  CHECK(acquired);
  check_daemon_unaffected();
}

TEST_CASE("hostile WebSocket messages: bad JSON is answered and oversized or binary or bad UTF-8 close cleanly") {
  auto ws = authenticated_websocket();
  SUBCASE("bad JSON and invalid requests are answered, and the connection serves on") {
    REQUIRE(ws->send("{\"jsonrpc\":"));
    const json parse_error = next_message(*ws);
    check_error(parse_error, -32700, "parse_error");
    CHECK(parse_error["id"].is_null());
    REQUIRE(ws->send("{\"jsonrpc\":\"2.0\",\"method\":7,\"id\":3}"));
    check_error(next_message(*ws), -32600, "invalid_request");
    // Two JSON texts in one message are not one JSON text.
    REQUIRE(ws->send(request_text("system.ping", 4) + "\n" + request_text("system.ping", 5)));
    check_error(next_message(*ws), -32700, "parse_error");
    // No blank-line rule on a WebSocket: an empty message is not a JSON text.
    REQUIRE(ws->send(""));
    check_error(next_message(*ws), -32700, "parse_error");
    CHECK(call(*ws, "system.ping", 6)["result"] == json{{"pong", true}});
  }
  SUBCASE("a message of exactly the limit is read, one byte more closes with 1009") {
    // A ping padded with blanks to the limit is still one JSON text.
    std::string padded = request_text("system.ping", 8);
    padded.append(kMaxMessageBytes - padded.size(), ' ');
    REQUIRE(ws->send(padded));
    CHECK(next_message(*ws)["result"] == json{{"pong", true}});
    padded.push_back(' ');
    ws->send(padded);  // the daemon may close before all of it is written
    const auto closed = closing_of(*ws, kAnswerTimeout);
    CHECK(closed.status == WsStatus::closed);
    CHECK(closed.close_code == 1009);
  }
  SUBCASE("a binary message closes with 1003") {
    REQUIRE(ws->send(request_text("system.ping", 9), /*binary=*/true));
    const auto closed = closing_of(*ws, kAnswerTimeout);
    CHECK(closed.status == WsStatus::closed);
    CHECK(closed.close_code == 1003);
  }
  SUBCASE("a text message that is not UTF-8 closes with 1007") {
    REQUIRE(ws->send("{\"jsonrpc\":\"2.0\",\"method\":\"system.ping\",\"id\":\"\xC0\xAF\"}"));
    const auto closed = closing_of(*ws, kAnswerTimeout);
    CHECK(closed.status == WsStatus::closed);
    CHECK(closed.close_code == 1007);
  }
  check_daemon_unaffected();
}

TEST_CASE("hostile WebSocket connections: silent and non-reading and flooding clients and too many of them") {
  SUBCASE("a silent client is closed with 1001 after the idle timeout") {
    auto ws = open_websocket();
    const auto started = std::chrono::steady_clock::now();
    const auto closed = closing_of(*ws, 8000ms);
    CHECK(closed.status == WsStatus::closed);
    CHECK(closed.close_code == 1001);
    CHECK(std::chrono::steady_clock::now() - started >= 1500ms);
  }
  SUBCASE("a flood of pipelined calls: each id answered once, beyond 32 in flight too_many_requests") {
    auto ws = authenticated_websocket();
    constexpr int kPings = 2000;
    for (int id = 0; id < kPings; ++id) REQUIRE(ws->send(request_text("system.ping", id)));
    std::vector<int> answered(kPings, 0);
    for (int i = 0; i < kPings; ++i) {
      const json message = next_message(*ws, "system.ping");
      CHECK_MESSAGE(message.contains("result"), message.dump());  // a ping never waits: never 32 in flight
      const int id = message["id"].get<int>();
      REQUIRE((id >= 0 && id < kPings));
      ++answered[id];
    }
    CHECK(std::all_of(answered.begin(), answered.end(), [](int n) { return n == 1; }));
    // A half-turn (about 0.45 s at --time-scale 4) and 100 readings queued
    // behind it: the line limit's window of 32 fills, the rest is refused.
    REQUIRE(call(*ws, "control.acquire", "acquire").contains("result"));
    REQUIRE(call(*ws, "instrument.move", "home", {{"hz", 0.0}, {"v", 1.5}}).contains("result"));
    REQUIRE(ws->send(request_text("instrument.move", "turn", {{"hz", 3.1}, {"v", 1.5}})));
    constexpr int kReadings = 100;
    for (int id = 0; id < kReadings; ++id) REQUIRE(ws->send(request_text("instrument.angles", id)));
    int results = 0;
    int refused = 0;
    for (int i = 0; i < kReadings + 1; ++i) {
      const json message = next_message(*ws);
      if (message["id"] == "turn") {
        CHECK_MESSAGE(message.contains("result"), message.dump());
      } else if (message.contains("result")) {
        ++results;
      } else {
        check_error(message, -32006, "too_many_requests");
        ++refused;
      }
    }
    CHECK(results + refused == kReadings);
    CHECK(results >= 31);  // the move and 31 readings fill the window
    CHECK(refused >= 1);
  }
  SUBCASE("a client that does not read its answers is closed, and its slot freed") {
    auto ws = authenticated_websocket();
    ws->set_receive_buffer(4096);
    // Each system.schema answer is the whole protocol document; a few dozen
    // exceed the 4 MiB queue.
    bool send_failed = false;
    for (int id = 0; id < 400 && !send_failed; ++id) send_failed = !ws->send(request_text("system.schema", id));
    auto watcher = authenticated_websocket();
    int clients = -1;
    for (int attempt = 0; attempt < 100; ++attempt) {
      clients = call(*watcher, "system.status", attempt)["result"]["clients"].get<int>();
      if (clients == 1) break;
      std::this_thread::sleep_for(50ms);
    }
    CHECK_MESSAGE(clients == 1, "the non-reading client was not closed");
  }
  SUBCASE("the client beyond --max-clients is told too_many_clients and closed with 1013") {
    std::vector<std::unique_ptr<WebSocketClient>> held;
    for (unsigned i = 0; i < kMaxClients; ++i) held.push_back(authenticated_websocket());
    auto refused = open_websocket();
    check_error(next_message(*refused), -32005, "too_many_clients");
    const auto closed = closing_of(*refused, kAnswerTimeout);
    CHECK(closed.status == WsStatus::closed);
    CHECK(closed.close_code == 1013);
    // A TCP client is refused too: one pool of clients for both ports.
    auto tcp = RawConnection::open(harness().port());
    REQUIRE(tcp != nullptr);
    const auto line = tcp->read_line(kAnswerTimeout);
    REQUIRE(line.status == RawConnection::Status::line);
    check_error(checked(line.line), -32005, "too_many_clients");
  }
  check_daemon_unaffected();
}

TEST_CASE("the HTTP port: the embedded page, unknown paths and methods, limits, garbage and foreign origins") {
  SUBCASE("GET / is the embedded index.html with its content type and ETag") {
    const std::string answer = http_exchange("GET / HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    CHECK(status_line(answer) == "HTTP/1.1 200 OK");
    CHECK(answer.find("Content-Type: text/html; charset=utf-8\r\n") != std::string::npos);
    const auto body = answer.substr(answer.find("\r\n\r\n") + 4);
    CHECK(body == file_text(fs::path(TACHY_TEST_DATA_DIR) / ".." / ".." / "firmware" / "web" / "index.html"));
    const auto etag_at = answer.find("ETag: ");
    REQUIRE(etag_at != std::string::npos);
    const std::string etag = answer.substr(etag_at + 6, answer.find('\r', etag_at) - etag_at - 6);
    const std::string again = http_exchange("GET /index.html HTTP/1.1\r\nHost: 127.0.0.1\r\nIf-None-Match: " + etag +
                                            "\r\nConnection: close\r\n\r\n");
    CHECK(status_line(again) == "HTTP/1.1 304 Not Modified");
    const std::string script = http_exchange("HEAD /status.js HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    CHECK(status_line(script) == "HTTP/1.1 200 OK");
    CHECK(script.find("Content-Type: text/javascript; charset=utf-8\r\n") != std::string::npos);
    CHECK(script.substr(script.find("\r\n\r\n") + 4).empty());
  }
  SUBCASE("unknown paths answer 404, other methods 405, /rpc without an upgrade 426") {
    CHECK(status_line(http_exchange("GET /etc/passwd HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")) ==
          "HTTP/1.1 404 Not Found");
    CHECK(status_line(http_exchange("GET /../CMakeLists.txt HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")) ==
          "HTTP/1.1 404 Not Found");
    const std::string post =
        http_exchange("POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 2\r\nConnection: close\r\n\r\n{}");
    CHECK(status_line(post) == "HTTP/1.1 405 Method Not Allowed");
    CHECK(post.find("Allow: GET, HEAD\r\n") != std::string::npos);
    CHECK(status_line(http_exchange("GET /rpc HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")) ==
          "HTTP/1.1 426 Upgrade Required");
  }
  SUBCASE("oversized headers answer 431, oversized bodies 413, garbage 400, each then closed") {
    const std::string huge_header = "GET / HTTP/1.1\r\nHost: x\r\nX-Pad: " + std::string(9000, 'a') + "\r\n\r\n";
    CHECK(status_line(http_exchange(huge_header)) == "HTTP/1.1 431 Request Header Fields Too Large");
    CHECK(status_line(http_exchange("POST / HTTP/1.1\r\nHost: x\r\nContent-Length: 100000\r\n\r\n")) ==
          "HTTP/1.1 413 Payload Too Large");
    CHECK(status_line(http_exchange("\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n")) ==
          "HTTP/1.1 400 Bad Request");
    // The TCP port's protocol on the HTTP port is garbage too.
    CHECK(status_line(http_exchange(request_text("system.ping") + "\n\n")) == "HTTP/1.1 400 Bad Request");
  }
  SUBCASE("a request that never completes is closed after the request deadline") {
    auto slow = RawConnection::open(harness().http_port());
    REQUIRE(slow != nullptr);
    REQUIRE(slow->send("GET / HTTP/1.1\r\nHost: x\r\n"));
    const auto started = std::chrono::steady_clock::now();
    CHECK(slow->wait_closed(8000ms));
    CHECK(std::chrono::steady_clock::now() - started >= 1500ms);
  }
  SUBCASE("a browser page of another origin may not open /rpc") {
    unsigned refusal = 0;
    CHECK(WebSocketClient::open(harness().http_port(), "http://evil.example", &refusal) == nullptr);
    CHECK(refusal == 403);
    const std::string host = "http://127.0.0.1:" + std::to_string(harness().http_port());
    CHECK(WebSocketClient::open(harness().http_port(), host) != nullptr);
  }
  check_daemon_unaffected();
}
