// SPDX-License-Identifier: Apache-2.0
// A daemon started with --token-file: every connection authenticates with
// system.auth first (PROTOCOL.md §2.2).
#include <doctest/doctest.h>

#include <fstream>
#include <string>

#include "daemon_fixture.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;

namespace {

/// A token file beside the test's journal, removed with it.
class TokenFile {
 public:
  explicit TokenFile(const std::string& contents) {
    path_ = std::filesystem::temp_directory_path() /
            ("tachy-token-" + std::to_string(std::random_device{}()) + ".txt");
    std::ofstream(path_) << contents;
  }
  ~TokenFile() {
    std::error_code ignored;
    std::filesystem::remove(path_, ignored);
  }
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

app::DaemonOptions with_token(const TokenFile& file) {
  app::DaemonOptions options;
  options.token_file = file.path();
  return options;
}

}  // namespace

TEST_CASE("with a token every method but system.auth and system.version answers unauthorized until auth") {
  TokenFile token("s3cret\r\n");  // trailing CR and newline are not part of it
  DaemonFixture daemon(with_token(token));
  auto client = daemon.connect();
  for (const char* method : {"system.ping", "system.status", "system.methods", "instrument.angles", "instrument.info",
                             "control.acquire", "journal.list", "job.list"}) {
    CAPTURE(method);
    const auto r = client->call(method);
    REQUIRE(std::holds_alternative<protocol_client::CallError>(r));
    CHECK(std::get<protocol_client::CallError>(r).code == -32003);
    CHECK(error_code_of(r) == "unauthorized");
  }
  CHECK(error_code_of(client->call("events.subscribe", {{"topics", {"state"}}})) == "unauthorized");
  CHECK(expect_ok(client->call("system.version"))["protocol"] == 1);
  // Unknown methods and bad lines are answered as usual, without auth.
  CHECK(error_code_of(client->call("no.such")) == "method_not_found");

  // A wrong token changes nothing.
  CHECK(error_code_of(client->call("system.auth", {{"token", "wrong"}})) == "unauthorized");
  CHECK(error_code_of(client->call("system.auth", {{"token", "s3cret "}})) == "unauthorized");
  CHECK(error_code_of(client->call("system.ping")) == "unauthorized");
  // A missing token is a params error, not an auth failure.
  CHECK(error_code_of(client->call("system.auth")) == "invalid_params");

  const auto ok = expect_ok(client->call("system.auth", {{"token", "s3cret"}}));
  CHECK(ok["authenticated"] == true);
  CHECK(ok["required"] == true);
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);
  expect_ok(client->call("control.acquire"));
  CHECK(expect_ok(client->call("instrument.measure"))["d"].get<double>() > 0.0);
}

TEST_CASE("authentication is per connection") {
  TokenFile token("tok-42");
  DaemonFixture daemon(with_token(token));
  auto first = daemon.connect();
  auto second = daemon.connect();
  expect_ok(first->call("system.auth", {{"token", "tok-42"}}));
  CHECK(expect_ok(first->call("system.ping"))["pong"] == true);
  CHECK(error_code_of(second->call("system.ping")) == "unauthorized");
  // A new connection starts unauthenticated again.
  first.reset();
  auto third = daemon.connect();
  CHECK(error_code_of(third->call("system.ping")) == "unauthorized");
  // Control cannot be taken before auth, even when nobody holds it.
  CHECK(error_code_of(third->call("control.acquire")) == "unauthorized");
  expect_ok(third->call("system.auth", {{"token", "tok-42"}}));
  CHECK(expect_ok(third->call("control.acquire"))["controller"] == true);
}

TEST_CASE("an unauthorized notification gets no answer and the next request does") {
  TokenFile token("quiet");
  DaemonFixture daemon(with_token(token));
  auto client = daemon.connect();
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","method":"instrument.stop"})"));
  REQUIRE_FALSE(client->send_line(R"({"jsonrpc":"2.0","id":"after","method":"system.version"})"));
  const auto reply = nlohmann::json::parse(std::get<std::string>(client->read_line(5s)));
  CHECK(reply["id"] == "after");
  CHECK(reply.contains("result"));
}

TEST_CASE("without a token system.auth accepts anything and says none is required") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  const auto r = expect_ok(client->call("system.auth", {{"token", "whatever"}}));
  CHECK(r["authenticated"] == true);
  CHECK(r["required"] == false);
}

TEST_CASE("a daemon refuses to start with an empty token file or on a public address without one") {
  TokenFile empty("\n");
  boost::asio::io_context io;
  app::DaemonOptions options;
  options.token_file = empty.path();
  options.journal_dir = (std::filesystem::temp_directory_path() / "tachy-auth-refused").string();
  auto created = app::Daemon::create(io, options);
  REQUIRE(std::holds_alternative<std::string>(created));
  CHECK(std::get<std::string>(created).find("token") != std::string::npos);
  app::DaemonOptions open_options;
  open_options.listen = {"0.0.0.0", 0};
  open_options.journal_dir = options.journal_dir;
  auto refused = app::Daemon::create(io, open_options);
  REQUIRE(std::holds_alternative<std::string>(refused));
  CHECK(std::get<std::string>(refused).find("--token-file") != std::string::npos);
  // The HTTP port (page and WebSocket) follows the same rule.
  app::DaemonOptions open_http = open_options;
  open_http.listen = {"127.0.0.1", 0};
  open_http.http = app::ListenAddress{"0.0.0.0", 0};
  auto refused_http = app::Daemon::create(io, open_http);
  REQUIRE(std::holds_alternative<std::string>(refused_http));
  CHECK(std::get<std::string>(refused_http).find("--http 0.0.0.0") != std::string::npos);
  CHECK(std::get<std::string>(refused_http).find("--token-file") != std::string::npos);
  std::error_code ignored;
  std::filesystem::remove_all(options.journal_dir, ignored);
}

TEST_CASE("a daemon given a station name that cannot name its journal file says --station-name, not --journal") {
  boost::asio::io_context io;
  app::DaemonOptions options;
  options.journal_dir = (std::filesystem::temp_directory_path() / "tachy-station-refused").string();
  options.station_name = "bad name!";
  auto refused = app::Daemon::create(io, options);
  REQUIRE(std::holds_alternative<std::string>(refused));
  const std::string& message = std::get<std::string>(refused);
  CHECK(message.starts_with("--station-name: "));
  CHECK(message.find("bad name!") != std::string::npos);
  std::error_code ignored;
  std::filesystem::remove_all(options.journal_dir, ignored);
}
