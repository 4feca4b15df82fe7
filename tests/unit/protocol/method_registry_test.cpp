// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/method_registry.hpp"

#include "tachy/protocol/params.hpp"

#include <doctest/doctest.h>

#include <stdexcept>
#include <string>

using namespace tachy::protocol;
using nlohmann::json;

namespace {

/// Stands in for a daemon session.
struct Session {
  bool controller = false;
  int calls = 0;
};

using Registry = MethodRegistry<Session>;

Outcome echo(const json& params, Session& session) {
  ++session.calls;
  ParamReader p{params};
  const std::string text = p.string("text");
  if (auto failure = p.finish()) return *failure;
  return json{{"text", text}};
}

Registry make_registry() {
  Registry registry;
  registry.add({"system.echo", "returns its text", false, true}, echo);
  registry.add({"instrument.laser", "switches the laser", true, true}, [](const json&, Session& session) -> Outcome {
    ++session.calls;
    return json{{"on", true}};
  });
  registry.add({"system.fail", "always throws", false, false}, [](const json&, Session&) -> Outcome {
    throw std::runtime_error("boom");
  });
  return registry;
}

/// The daemon's checks in miniature: control for requires_control.
std::optional<RpcFailure> admit(const MethodInfo& info, Session& session) {
  if (info.requires_control && !session.controller) return RpcFailure::app(AppError::not_controller);
  return std::nullopt;
}

Request request(std::string method, json params, std::optional<json> id) {
  return Request{std::move(method), std::move(params), std::move(id)};
}

}  // namespace

TEST_CASE("registered methods are found with their metadata") {
  const Registry registry = make_registry();
  CHECK(registry.size() == 3);
  const auto* laser = registry.find("instrument.laser");
  REQUIRE(laser != nullptr);
  CHECK(laser->info.requires_control);
  CHECK(laser->info.description == "switches the laser");
  CHECK(registry.find("instrument.lasers") == nullptr);
  CHECK(registry.find("") == nullptr);
}

TEST_CASE("describe lists every method sorted by name for system.methods") {
  const json methods = make_registry().describe();
  REQUIRE(methods.size() == 3);
  CHECK(methods[0] == json{{"name", "instrument.laser"},
                           {"description", "switches the laser"},
                           {"requires_control", true},
                           {"requires_auth", true},
                           {"immediate", false}});
  CHECK(methods[1]["name"] == "system.echo");
  CHECK(methods[2]["name"] == "system.fail");
  CHECK(methods[2]["requires_auth"] == false);
}

TEST_CASE("bad registrations are programming errors") {
  Registry registry = make_registry();
  const auto handler = [](const json&, Session&) -> Outcome { return json{}; };
  CHECK_THROWS_WITH_AS(registry.add({"system.echo", "again"}, handler), "method system.echo is already registered",
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(registry.add({"x.y", "no handler"}, nullptr), "method x.y: handler is empty",
                       std::invalid_argument);
  CHECK(registry.size() == 3);
}

TEST_CASE("method names must be dotted lowercase and descriptions one line") {
  const auto problem = [](std::string name, std::string description = "does things") {
    return method_info_problem(MethodInfo{std::move(name), std::move(description)});
  };
  CHECK(problem("scan.start") == std::nullopt);
  CHECK(problem("system.methods") == std::nullopt);
  CHECK(problem("get_data") == std::nullopt);
  CHECK(problem("job.step2") == std::nullopt);
  CHECK(problem("") == "method name must not be empty");
  CHECK(problem("rpc.discover") == R"(method name "rpc.discover" is reserved: "rpc." names belong to JSON-RPC itself)");
  CHECK(problem("Scan.start") == R"(method name "Scan.start" must be dotted lowercase segments like "scan.start")");
  CHECK(problem("scan-start").has_value());
  CHECK(problem("2d.fit").has_value());
  CHECK(problem("scan._x").has_value());
  CHECK(problem("scan..start") == R"(method name "scan..start" has an empty segment)");
  CHECK(problem(".scan") == R"(method name ".scan" has an empty segment)");
  CHECK(problem("scan.") == R"(method name "scan." has an empty segment)");
  CHECK(problem("scan.start", "") == "method scan.start has no description");
  CHECK(problem("scan.start", "two\nlines") == "method scan.start: the description must be one line");
}

TEST_CASE("only an immediate method may be marked as never waiting") {
  CHECK(method_info_problem(MethodInfo{"system.ping", "liveness", false, true, true, true}) == std::nullopt);
  CHECK(method_info_problem(MethodInfo{"system.ping", "liveness", false, true, false, true}) ==
        "method system.ping: only an immediate method can run within the read of its line (never_waits)");
}

TEST_CASE("dispatch answers a request with the handler's result") {
  const Registry registry = make_registry();
  Session session;
  const auto response = registry.dispatch(request("system.echo", json{{"text", "hi"}}, 1), session, admit);
  REQUIRE(response.has_value());
  CHECK(*response == make_result(1, json{{"text", "hi"}}));
  CHECK(session.calls == 1);
}

TEST_CASE("dispatch turns handler failures into error responses") {
  const Registry registry = make_registry();
  Session session;
  const auto response = registry.dispatch(request("system.echo", json{{"txt", "hi"}}, "a"), session, admit);
  REQUIRE(response.has_value());
  CHECK((*response)["id"] == "a");
  CHECK((*response)["error"]["code"] == -32602);
  CHECK((*response)["error"]["message"] ==
        "params.text: missing required parameter; params.txt: unknown parameter");
}

TEST_CASE("an unknown method is method-not-found naming it") {
  const Registry registry = make_registry();
  Session session;
  const auto response = registry.dispatch(request("system.nope", nullptr, 4), session, admit);
  REQUIRE(response.has_value());
  CHECK((*response)["error"]["code"] == -32601);
  CHECK((*response)["error"]["message"] == R"(method not found: "system.nope" (system.methods lists them))");
  CHECK((*response)["error"]["data"]["code"] == "method_not_found");
}

TEST_CASE("admission refuses before the handler runs") {
  const Registry registry = make_registry();
  Session session;
  const auto refused = registry.dispatch(request("instrument.laser", nullptr, 2), session, admit);
  REQUIRE(refused.has_value());
  CHECK((*refused)["error"]["code"] == static_cast<int>(AppError::not_controller));
  CHECK((*refused)["error"]["data"]["code"] == "not_controller");
  CHECK(session.calls == 0);

  session.controller = true;
  const auto allowed = registry.dispatch(request("instrument.laser", nullptr, 3), session, admit);
  CHECK(*allowed == make_result(3, json{{"on", true}}));
  CHECK(session.calls == 1);
}

TEST_CASE("a throwing handler becomes an internal error and the registry stays usable") {
  const Registry registry = make_registry();
  Session session;
  const auto response = registry.dispatch(request("system.fail", nullptr, 5), session, admit);
  REQUIRE(response.has_value());
  CHECK((*response)["error"]["code"] == -32603);
  CHECK((*response)["error"]["message"] == "internal error in system.fail: boom");
  CHECK(registry.dispatch(request("system.echo", json{{"text", "x"}}, 6), session, admit).has_value());
}

TEST_CASE("notifications run but are never answered even when they fail") {
  const Registry registry = make_registry();
  Session session;
  CHECK(registry.dispatch(request("system.echo", json{{"text", "x"}}, std::nullopt), session, admit) == std::nullopt);
  CHECK(session.calls == 1);
  CHECK(registry.dispatch(request("system.nope", nullptr, std::nullopt), session, admit) == std::nullopt);
  CHECK(registry.dispatch(request("system.fail", nullptr, std::nullopt), session, admit) == std::nullopt);
  CHECK(registry.dispatch(request("instrument.laser", nullptr, std::nullopt), session, admit) == std::nullopt);
  CHECK(session.calls == 1);  // refused by admission: the handler did not run
}

TEST_CASE("the registry is generic in its context and result types") {
  // A daemon with coroutine handlers would use its awaitable type as Result;
  // a plain string shows that nothing assumes Outcome outside dispatch().
  MethodRegistry<int, std::string> registry;
  registry.add({"job.name", "names a job"}, [](const json& params, int& counter) {
    ++counter;
    return params.value("name", std::string{"unnamed"});
  });
  int counter = 0;
  const auto* entry = registry.find("job.name");
  REQUIRE(entry != nullptr);
  CHECK(entry->handler(json{{"name", "wall"}}, counter) == "wall");
  CHECK(entry->handler(json::object(), counter) == "unnamed");
  CHECK(counter == 2);
}
