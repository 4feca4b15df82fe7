// SPDX-License-Identifier: Apache-2.0
// The SAX document builder behind parse_line against json::parse: the same
// documents for valid text, the same error text for invalid text, and every
// repeated member name found.
#include "json_dom_builder.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <vector>

using nlohmann::json;
using tachy::protocol::detail::JsonDomBuilder;

namespace {

struct Built {
  bool ok = false;
  json document;
  std::string error_what;
  std::optional<std::string> first_duplicate;
};

Built build(const std::string& text) {
  Built built;
  JsonDomBuilder builder(built.document);
  built.ok = json::sax_parse(text.begin(), text.end(), &builder);
  built.error_what = builder.error_what();
  built.first_duplicate = builder.first_duplicate();
  return built;
}

std::string parse_exception_what(const std::string& text) {
  try {
    const json ignored = json::parse(text);
  } catch (const json::exception& error) {
    return error.what();
  }
  return {};
}

json random_value(std::mt19937_64& rng, int depth) {
  std::uniform_int_distribution<int> kind(0, depth >= 4 ? 5 : 7);
  const std::vector<std::string> names = {"a", "id", "method", "params", "é", "\"q\"", "tab\t", "", "\\", "日本"};
  std::uniform_int_distribution<std::size_t> pick(0, names.size() - 1);
  switch (kind(rng)) {
    case 0:
      return nullptr;
    case 1:
      return (rng() & 1U) != 0;
    case 2:
      return static_cast<std::int64_t>(rng()) >> (rng() % 64);
    case 3:
      return static_cast<std::uint64_t>(rng());
    case 4:
      return std::uniform_real_distribution<double>(-1e6, 1e6)(rng) * std::pow(10.0, static_cast<int>(rng() % 40) - 20);
    case 5:
      return names[pick(rng)] + std::to_string(rng() % 100);
    case 6: {
      json array = json::array();
      for (std::size_t i = rng() % 5; i > 0; --i) array.push_back(random_value(rng, depth + 1));
      return array;
    }
    default: {
      json object = json::object();
      for (std::size_t i = rng() % 5; i > 0; --i) object[names[pick(rng)]] = random_value(rng, depth + 1);
      return object;
    }
  }
}

}  // namespace

TEST_CASE("valid text builds the document json::parse builds") {
  std::mt19937_64 rng(20261223);
  for (int trial = 0; trial < 2000; ++trial) {
    const json value = random_value(rng, 0);
    const std::string text = value.dump(trial % 3 == 0 ? 2 : -1);
    CAPTURE(text);
    const Built built = build(text);
    REQUIRE(built.ok);
    CHECK(built.error_what.empty());
    CHECK_FALSE(built.first_duplicate);
    CHECK(built.document == json::parse(text));
    CHECK(built.document.dump() == json::parse(text).dump());
  }
  // Literals the generator does not write.
  for (const char* text : {"0", "-0", "1e-400", "18446744073709551615", "18446744073709551616", "-9223372036854775808",
                           "1.5E+3", R"("\u00e9\ud83d\ude00\n")", " [ ] ", "{}", R"([[[]],{"a":[{}]}])"}) {
    CAPTURE(text);
    const Built built = build(text);
    REQUIRE(built.ok);
    CHECK(built.document == json::parse(text));
    CHECK(built.document.dump() == json::parse(text).dump());
  }
}

TEST_CASE("invalid text fails with the error json::parse throws") {
  for (const char* text : {"", "   ", "{", "[1,2", R"({"a":1,})", R"({"a":1} x)", R"({"a":1}{"b":2})", "{\"a\":01}",
                           "{'a':1}", "\x01", "nul", "[1e400]", "-1e400", R"({"a":"\ud800"})", "\"\xff\"",
                           R"({"a" 1})", "[,]", "tru", "1.", "-"}) {
    CAPTURE(text);
    const Built built = build(text);
    CHECK_FALSE(built.ok);
    CHECK_FALSE(built.error_what.empty());
    CHECK(built.error_what == parse_exception_what(text));
  }
}

TEST_CASE("the first member name that repeats within one object is reported") {
  CHECK(build(R"({"method":"a","method":"b"})").first_duplicate == "method");
  CHECK(build(R"({"x":{"a":1,"b":2,"a":3},"y":1,"y":2})").first_duplicate == "a");
  CHECK(build(R"([{"k":1},{"k":2,"j":1,"k":3}])").first_duplicate == "k");
  // The same name in different objects, nested or side by side, is fine.
  const Built fine = build(R"({"a":{"a":{"a":1}},"b":[{"a":1},{"a":2}],"c":{"b":1}})");
  REQUIRE(fine.ok);
  CHECK_FALSE(fine.first_duplicate);
  CHECK(fine.document["b"][1]["a"] == 2);
  // A repeated name keeps the last value, as json::parse does.
  const Built repeated = build(R"({"a":1,"b":2,"a":[3]})");
  CHECK(repeated.document == json::parse(R"({"a":1,"b":2,"a":[3]})"));
}
