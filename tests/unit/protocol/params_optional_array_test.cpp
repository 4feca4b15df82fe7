// SPDX-License-Identifier: Apache-2.0
#include <doctest/doctest.h>

#include "tachy/protocol/params.hpp"

using tachy::protocol::ParamReader;

TEST_CASE("optional_number_array: absent or null is not given; present is checked like number_array") {
  const nlohmann::json params = {{"pixel", {1.5, 2.0}}, {"none", nullptr}, {"short", {1.0}}};
  ParamReader p{params};
  const auto pixel = p.optional_number_array("pixel", 2, 2);
  REQUIRE(pixel.has_value());
  CHECK(*pixel == std::vector<double>{1.5, 2.0});
  CHECK_FALSE(p.optional_number_array("none", 2, 2).has_value());
  CHECK_FALSE(p.optional_number_array("absent", 2, 2).has_value());
  (void)p.optional_number_array("short", 2, 2);
  const auto failure = p.finish();
  REQUIRE(failure.has_value());
  CHECK(failure->message.find("params.short") != std::string::npos);
  CHECK(failure->message.find("absent") == std::string::npos);
}
