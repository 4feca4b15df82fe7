// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/params.hpp"

#include <doctest/doctest.h>

#include <array>
#include <limits>
#include <string>

using namespace tachy::protocol;
using nlohmann::json;

namespace {

constexpr std::array<std::string_view, 3> kModes{"fast", "standard", "precise"};

/// The message of the failure a reader ends with; "" when it succeeds.
std::string failure_message(ParamReader& reader) {
  const auto failure = reader.finish();
  if (!failure) return {};
  CHECK(failure->code == -32602);
  CHECK(failure->data["code"] == "invalid_params");
  return failure->message;
}

/// Reads one field with `read` from {"x": value} and returns the message.
template <class Read>
std::string message_for(const json& value, Read read) {
  const json params{{"x", value}};
  ParamReader reader{params};
  read(reader);
  return failure_message(reader);
}

/// "u100", "u101", …; built with append, since g++ 12 warns falsely
/// (-Wrestrict) on operator+ of a literal and a temporary string.
std::string fmt_key(int i) {
  std::string key = "u";
  key.append(std::to_string(100 + i));
  return key;
}

}  // namespace

TEST_CASE("well-formed params are read with their types") {
  const json params = json::parse(R"({"hz_rad":1.25,"count":12,"laser":true,"name":"north wall",
      "mode":"precise","gain":3,"weights":[1,2.5,-3]})");
  ParamReader p{params};
  CHECK(p.number("hz_rad") == 1.25);
  CHECK(p.integer("count", 1, 100) == 12);
  CHECK(p.boolean("laser"));
  CHECK(p.string("name") == "north wall");
  CHECK(p.enumeration("mode", kModes) == "precise");
  CHECK(p.number("gain") == 3.0);  // an integer literal is a number
  CHECK(p.number_array("weights", 1, 10) == std::vector<double>{1.0, 2.5, -3.0});
  CHECK(p.optional_number("absent") == std::nullopt);
  CHECK(p.finish() == std::nullopt);
}

TEST_CASE("a wrong type names the field and what was found") {
  CHECK(message_for("12", [](ParamReader& p) { (void)p.number("x"); }) ==
        "params.x: expected a finite number, got string");
  CHECK(message_for(true, [](ParamReader& p) { (void)p.number("x"); }) ==
        "params.x: expected a finite number, got boolean");
  CHECK(message_for(nullptr, [](ParamReader& p) { (void)p.number("x"); }) ==
        "params.x: expected a finite number, got null");
  CHECK(message_for(1, [](ParamReader& p) { (void)p.boolean("x"); }) == "params.x: expected a boolean, got number");
  CHECK(message_for(json::array(), [](ParamReader& p) { (void)p.string("x"); }) ==
        "params.x: expected a string, got array");
  CHECK(message_for("3", [](ParamReader& p) { (void)p.integer("x", 0, 10); }) ==
        "params.x: expected an integer, got string");
  CHECK(message_for(2, [](ParamReader& p) { (void)p.enumeration("x", kModes); }) ==
        "params.x: expected a string, got number");
  CHECK(message_for(json::object(), [](ParamReader& p) { (void)p.number_array("x", 0, 5); }) ==
        "params.x: expected an array of numbers, got object");
  CHECK(message_for(5, [](ParamReader& p) { (void)p.object("x"); }) == "params.x: expected an object, got number");
  CHECK(message_for("a", [](ParamReader& p) { (void)p.object_array("x", 0, 5); }) ==
        "params.x: expected an array of objects, got string");
}

TEST_CASE("a missing required param is named") {
  const json empty = json::object();
  ParamReader p{empty};
  CHECK(p.number("hz_rad") == 0.0);
  CHECK(failure_message(p) == "params.hz_rad: missing required parameter");
}

TEST_CASE("absent params read as an empty object") {
  const json absent;
  ParamReader none{absent};
  CHECK(none.optional_boolean("laser") == std::nullopt);
  CHECK(none.finish() == std::nullopt);
  ParamReader required{absent};
  (void)required.string("name");
  CHECK(failure_message(required) == "params.name: missing required parameter");
}

TEST_CASE("positional params are refused once without cascading") {
  const json params = json::array({1, 2});
  ParamReader p{params};
  (void)p.number("hz_rad");
  (void)p.number("v_rad");
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  CHECK(failure->message == "params: expected named parameters (an object), got array");
  CHECK(failure->data["errors"] == json::array({{{"field", "params"}, {"reason", "expected named parameters (an object), got array"}}}));
}

TEST_CASE("optional params treat null as not given but still check types") {
  const json params{{"a", nullptr}, {"b", "x"}};
  ParamReader p{params};
  CHECK(p.optional_number("a") == std::nullopt);
  CHECK(p.optional_number("b") == std::nullopt);
  CHECK(failure_message(p) == "params.b: expected a finite number, got string");
}

TEST_CASE("integers are range-checked and may be written as integral floats") {
  CHECK(message_for(2, [](ParamReader& p) { (void)p.integer("x", 3, 10000); }) ==
        "params.x: must be between 3 and 10000, got 2");
  CHECK(message_for(10001, [](ParamReader& p) { (void)p.integer("x", 3, 10000); }) ==
        "params.x: must be between 3 and 10000, got 10001");
  CHECK(message_for(-5, [](ParamReader& p) { (void)p.integer("x", 0, 10); }) ==
        "params.x: must be between 0 and 10, got -5");
  CHECK(message_for(2.5, [](ParamReader& p) { (void)p.integer("x", 0, 10); }) ==
        "params.x: expected an integer, got 2.5");
  CHECK(message_for(std::numeric_limits<std::uint64_t>::max(), [](ParamReader& p) { (void)p.integer("x", 0, 10); }) ==
        "params.x: must be between 0 and 10, got 18446744073709551615");
  CHECK(message_for(1e20, [](ParamReader& p) { (void)p.integer("x", 0, 10); }) ==
        "params.x: must be between 0 and 10, got 1e+20");

  const json params = json::parse(R"({"a":3.0,"b":1e3,"c":-7,"d":9223372036854775807})");
  ParamReader p{params};
  CHECK(p.integer("a", 0, 10) == 3);
  CHECK(p.integer("b", 0, 5000) == 1000);
  CHECK(p.integer("c", -10, 0) == -7);
  CHECK(p.integer("d", 0, std::numeric_limits<std::int64_t>::max()) == std::numeric_limits<std::int64_t>::max());
  CHECK(p.finish() == std::nullopt);
}

TEST_CASE("numbers must be finite and within a range when one is given") {
  CHECK(message_for(std::numeric_limits<double>::infinity(), [](ParamReader& p) { (void)p.number("x"); }) ==
        "params.x: expected a finite number, got inf");
  CHECK(message_for(-std::numeric_limits<double>::infinity(), [](ParamReader& p) { (void)p.optional_number("x"); }) ==
        "params.x: expected a finite number, got -inf");
  CHECK(message_for(std::numeric_limits<double>::quiet_NaN(), [](ParamReader& p) { (void)p.number_in("x", 0, 1); }) ==
        "params.x: expected a finite number, got nan");
  CHECK(message_for(3.5, [](ParamReader& p) { (void)p.number_in("x", 0.0, 3.14); }) ==
        "params.x: must be between 0 and 3.14, got 3.5");
  CHECK(message_for(-0.25, [](ParamReader& p) { (void)p.optional_number_in("x", 0.0, 1.0); }) ==
        "params.x: must be between 0 and 1, got -0.25");

  const json params{{"lo", 0.0}, {"hi", 3.14}};
  ParamReader p{params};
  CHECK(p.number_in("lo", 0.0, 3.14) == 0.0);  // bounds are inclusive
  CHECK(p.optional_number_in("hi", 0.0, 3.14) == 3.14);
  CHECK(p.finish() == std::nullopt);
}

TEST_CASE("an enumeration lists the accepted values") {
  CHECK(message_for("turbo", [](ParamReader& p) { (void)p.enumeration("x", kModes); }) ==
        R"(params.x: must be one of "fast", "standard", "precise", got "turbo")");
  CHECK(message_for("FAST", [](ParamReader& p) { (void)p.optional_enumeration("x", kModes); }) ==
        R"(params.x: must be one of "fast", "standard", "precise", got "FAST")");
  const json empty = json::object();
  ParamReader p{empty};
  CHECK(p.optional_enumeration("mode", kModes) == std::nullopt);
  CHECK(p.finish() == std::nullopt);
}

TEST_CASE("array sizes are bounded and elements checked with their index") {
  CHECK(message_for(json::array({1, 2}), [](ParamReader& p) { (void)p.number_array("x", 3, 10000); }) ==
        "params.x: must have between 3 and 10000 elements, got 2");
  CHECK(message_for(json::array({1, "b", 3}), [](ParamReader& p) { (void)p.number_array("x", 1, 5); }) ==
        "params.x[1]: expected a finite number, got string");
  CHECK(message_for(json::array({json::object(), 4}), [](ParamReader& p) { (void)p.object_array("x", 1, 5); }) ==
        "params.x[1]: expected an object, got number");
  CHECK(message_for(json::array(), [](ParamReader& p) { (void)p.object_array("x", 3, 10000); }) ==
        "params.x: must have between 3 and 10000 elements, got 0");
}

TEST_CASE("arrays of objects are read element by element with paths") {
  const json params = json::parse(R"({"points":[{"hz_rad":0.1,"v_rad":1.5},{"hz_rad":0.2,"v_rad":"up"},
      {"hz_rad":0.3,"v_rad":1.4,"distance":2}]})");
  ParamReader p{params};
  std::vector<double> hz;
  for (ParamReader& point : p.object_array("points", 3, 10000)) {
    hz.push_back(point.number("hz_rad"));
    (void)point.number("v_rad");
  }
  CHECK(hz == std::vector<double>{0.1, 0.2, 0.3});
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  CHECK(failure->message ==
        "params.points[1].v_rad: expected a finite number, got string; params.points[2].distance: unknown parameter");
  CHECK(failure->data["errors"] ==
        json::parse(R"([{"field":"params.points[1].v_rad","reason":"expected a finite number, got string"},
                        {"field":"params.points[2].distance","reason":"unknown parameter"}])"));
}

TEST_CASE("nested objects read with their own paths") {
  const json params = json::parse(R"({"pose":{"x_m":1,"y_m":"2"}})");
  ParamReader p{params};
  ParamReader pose = p.object("pose");
  (void)pose.number("x_m");
  (void)pose.number("y_m");
  (void)pose.number("z_m");
  CHECK(p.optional_object("extra") == std::nullopt);
  CHECK(failure_message(p) ==
        "params.pose.y_m: expected a finite number, got string; params.pose.z_m: missing required parameter");
}

TEST_CASE("a missing or mistyped object reports once and its reader reads nothing") {
  const json empty = json::object();
  ParamReader p{empty};
  ParamReader pose = p.object("pose");
  CHECK(pose.number("x_m") == 0.0);
  CHECK(p.optional_object_array("targets", 1, 5) == std::nullopt);
  CHECK(failure_message(p) == "params.pose: missing required parameter");

  const json wrong{{"pose", 3}, {"targets", 4}};
  ParamReader q{wrong};
  (void)q.optional_object("pose")->number("x_m");
  (void)q.optional_object_array("targets", 1, 5);
  CHECK(failure_message(q) ==
        "params.pose: expected an object, got number; params.targets: expected an array of objects, got number");
}

TEST_CASE("unknown params are rejected by name to catch typos") {
  const json params{{"radius", 0.01}, {"centre_hz_rad", 1.0}};
  ParamReader p{params};
  (void)p.number("centre_hz_rad");
  (void)p.optional_number("radius_rad");
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  CHECK(failure->message == "params.radius: unknown parameter");
  CHECK(failure->data["errors"][0]["field"] == "params.radius");
}

TEST_CASE("unknown keys that are not plain names are quoted and bounded") {
  const std::string long_key(300, 'k');
  const json params{{"with space", 1}, {"new\nline", 2}, {long_key, 3}};
  ParamReader p{params};
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  // Reported in key order: "kkk…" < "new\nline" < "with space".
  CHECK(failure->data["errors"][0]["field"].get<std::string>().size() < 80);
  CHECK(failure->data["errors"][1]["field"] == R"(params."new\nline")");
  CHECK(failure->data["errors"][2]["field"] == R"(params."with space")");
  CHECK(failure->message.find('\n') == std::string::npos);
}

TEST_CASE("many failures are all listed in data and summarised in the message") {
  json params = json::object();
  for (int i = 0; i < 30; ++i) params[fmt_key(i)] = i;
  ParamReader p{params};
  (void)p.number("hz_rad");
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  CHECK(failure->message ==
        "params.hz_rad: missing required parameter; params.u100: unknown parameter; params.u101: unknown parameter; "
        "and 28 more");
  CHECK(failure->data["errors"].size() == ParamReader::kMaxReportedIssues);
}

TEST_CASE("finish is idempotent") {
  const json params{{"typo", 1}};
  ParamReader p{params};
  const auto first = p.finish();
  const auto second = p.finish();
  REQUIRE(first.has_value());
  REQUIRE(second.has_value());
  CHECK(first->message == second->message);
  CHECK(first->data == second->data);
}

TEST_CASE("reading a param twice does not make it unknown or duplicate errors") {
  const json params{{"a", "x"}};
  ParamReader p{params};
  (void)p.optional_string("a");
  (void)p.string("a");
  CHECK(p.finish() == std::nullopt);
}

TEST_CASE("the failure becomes an invalid-params response") {
  const json empty = json::object();
  ParamReader p{empty};
  (void)p.boolean("laser");
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  const json response = make_error(9, *failure);
  CHECK(response["error"]["code"] == -32602);
  CHECK(response["error"]["message"] == "params.laser: missing required parameter");
  CHECK(response["error"]["data"]["code"] == "invalid_params");
  CHECK(response["id"] == 9);
}
