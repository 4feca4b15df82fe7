// SPDX-License-Identifier: Apache-2.0
// The examples of JSON-RPC 2.0 §7 (https://www.jsonrpc.org/specification),
// run end to end: line → parse_line → MethodRegistry::dispatch → reply. The
// spec's methods take positional params, so this test registers its own
// handlers for them (tachy's methods take params by name).
#include "tachy/protocol/json_rpc.hpp"
#include "tachy/protocol/method_registry.hpp"

#include <doctest/doctest.h>

#include <string>
#include <vector>

using namespace tachy::protocol;
using nlohmann::json;

namespace {

struct Log {
  std::vector<std::string> notified;
};

using Registry = MethodRegistry<Log>;

Outcome sum(const json& params, Log&) {
  double total = 0.0;
  for (const json& value : params) total += value.get<double>();
  return json(total);
}

Registry spec_methods() {
  Registry registry;
  registry.add({"subtract", "minuend minus subtrahend"}, [](const json& params, Log&) -> Outcome {
    if (params.is_array()) return json(params[0].get<int>() - params[1].get<int>());
    return json(params["minuend"].get<int>() - params["subtrahend"].get<int>());
  });
  registry.add({"sum", "adds its params"}, sum);
  registry.add({"notify_sum", "adds, for nobody"}, sum);
  registry.add({"update", "takes an update"}, [](const json&, Log& log) -> Outcome {
    log.notified.emplace_back("update");
    return json(nullptr);
  });
  registry.add({"notify_hello", "says hello"}, [](const json&, Log& log) -> Outcome {
    log.notified.emplace_back("notify_hello");
    return json(nullptr);
  });
  registry.add({"get_data", "returns data"}, [](const json&, Log&) -> Outcome { return json::array({"hello", 5}); });
  return registry;
}

/// What a daemon session does with one line; nullopt means "send nothing".
std::optional<json> answer(const std::string& line, Log& log) {
  static const Registry registry = spec_methods();
  const ParsedLine parsed = parse_line(line);
  std::vector<json> responses;
  for (const Incoming& item : parsed.items) {
    if (const auto* rejected = std::get_if<Rejection>(&item)) {
      responses.push_back(rejected->response);
    } else if (auto response = registry.dispatch(std::get<Request>(item), log, [](const MethodInfo&, Log&) {
                 return std::optional<RpcFailure>{};
               })) {
      responses.push_back(std::move(*response));
    }
  }
  auto reply = assemble_reply(parsed.batch, std::move(responses));
  // Whatever is sent must fit on one NDJSON line and parse back unchanged.
  if (reply) {
    const std::string wire = serialise(*reply);
    CHECK(wire.find('\n') == std::string::npos);
    CHECK(json::parse(wire) == *reply);
  }
  return reply;
}

std::optional<json> answer(const std::string& line) {
  Log log;
  return answer(line, log);
}

/// The spec's expected error responses give only the code; messages and data
/// are the server's choice.
void check_error(const json& response, int code, const json& id) {
  CHECK(response["jsonrpc"] == "2.0");
  CHECK(response["error"]["code"] == code);
  CHECK(response["error"]["message"].is_string());
  CHECK(response["id"] == id);
  CHECK_FALSE(response.contains("result"));
}

}  // namespace

TEST_CASE("spec 7: rpc call with positional parameters") {
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "subtract", "params": [42, 23], "id": 1})") ==
        json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": 1})"));
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "subtract", "params": [23, 42], "id": 2})") ==
        json::parse(R"({"jsonrpc": "2.0", "result": -19, "id": 2})"));
}

TEST_CASE("spec 7: rpc call with named parameters") {
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "subtract", "params": {"subtrahend": 23, "minuend": 42}, "id": 3})") ==
        json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": 3})"));
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "subtract", "params": {"minuend": 42, "subtrahend": 23}, "id": 4})") ==
        json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": 4})"));
}

TEST_CASE("spec 7: a notification is not answered") {
  Log log;
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "update", "params": [1,2,3,4,5]})", log) == std::nullopt);
  CHECK(answer(R"({"jsonrpc": "2.0", "method": "foobar"})", log) == std::nullopt);
  CHECK(log.notified == std::vector<std::string>{"update"});
}

TEST_CASE("spec 7: rpc call of a non-existent method") {
  const auto reply = answer(R"({"jsonrpc": "2.0", "method": "foobar", "id": "1"})");
  REQUIRE(reply.has_value());
  check_error(*reply, -32601, "1");
}

TEST_CASE("spec 7: rpc call with invalid JSON") {
  const auto reply = answer(R"({"jsonrpc": "2.0", "method": "foobar, "params": "bar", "baz])");
  REQUIRE(reply.has_value());
  check_error(*reply, -32700, nullptr);
}

TEST_CASE("spec 7: rpc call with an invalid request object") {
  const auto reply = answer(R"({"jsonrpc": "2.0", "method": 1, "params": "bar"})");
  REQUIRE(reply.has_value());
  check_error(*reply, -32600, nullptr);
}

TEST_CASE("spec 7: batch call with invalid JSON") {
  const auto reply = answer(R"([
  {"jsonrpc": "2.0", "method": "sum", "params": [1,2,4], "id": "1"},
  {"jsonrpc": "2.0", "method")");
  REQUIRE(reply.has_value());
  REQUIRE(reply->is_object());
  check_error(*reply, -32700, nullptr);
}

TEST_CASE("spec 7: rpc call with an empty array") {
  const auto reply = answer("[]");
  REQUIRE(reply.has_value());
  REQUIRE(reply->is_object());
  check_error(*reply, -32600, nullptr);
}

TEST_CASE("spec 7: rpc call with an invalid batch but not empty") {
  const auto reply = answer("[1]");
  REQUIRE(reply.has_value());
  REQUIRE(reply->is_array());
  REQUIRE(reply->size() == 1);
  check_error((*reply)[0], -32600, nullptr);
}

TEST_CASE("spec 7: rpc call with an invalid batch") {
  const auto reply = answer("[1,2,3]");
  REQUIRE(reply.has_value());
  REQUIRE(reply->is_array());
  REQUIRE(reply->size() == 3);
  for (const json& response : *reply) check_error(response, -32600, nullptr);
}

TEST_CASE("spec 7: rpc call batch") {
  Log log;
  const auto reply = answer(R"([
        {"jsonrpc": "2.0", "method": "sum", "params": [1,2,4], "id": "1"},
        {"jsonrpc": "2.0", "method": "notify_hello", "params": [7]},
        {"jsonrpc": "2.0", "method": "subtract", "params": [42,23], "id": "2"},
        {"foo": "boo"},
        {"jsonrpc": "2.0", "method": "foo.get", "params": {"name": "myself"}, "id": "5"},
        {"jsonrpc": "2.0", "method": "get_data", "id": "9"}
    ])",
                            log);
  REQUIRE(reply.has_value());
  REQUIRE(reply->is_array());
  REQUIRE(reply->size() == 5);
  CHECK((*reply)[0] == json::parse(R"({"jsonrpc": "2.0", "result": 7, "id": "1"})"));
  CHECK((*reply)[1] == json::parse(R"({"jsonrpc": "2.0", "result": 19, "id": "2"})"));
  check_error((*reply)[2], -32600, nullptr);
  check_error((*reply)[3], -32601, "5");
  CHECK((*reply)[4] == json::parse(R"({"jsonrpc": "2.0", "result": ["hello", 5], "id": "9"})"));
  CHECK(log.notified == std::vector<std::string>{"notify_hello"});
}

TEST_CASE("spec 7: rpc call batch of all notifications returns nothing") {
  Log log;
  CHECK(answer(R"([
        {"jsonrpc": "2.0", "method": "notify_sum", "params": [1,2,4]},
        {"jsonrpc": "2.0", "method": "notify_hello", "params": [7]}
    ])",
               log) == std::nullopt);
  CHECK(log.notified == std::vector<std::string>{"notify_hello"});
}
