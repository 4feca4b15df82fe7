// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/error_codes.hpp"

#include <doctest/doctest.h>

#include <set>
#include <string>

using namespace tachy::protocol;

TEST_CASE("application errors have unique numbers and strings in the reserved range") {
  std::set<int> numbers;
  std::set<std::string> codes;
  for (const auto& entry : app_errors()) {
    const int number = static_cast<int>(entry.error);
    CHECK(number <= -32000);
    CHECK(number >= -32099);
    CHECK(numbers.insert(number).second);
    CHECK(codes.insert(std::string{entry.code}).second);
    CHECK(app_error_from_code(entry.code) == entry.error);
    CHECK(info(entry.error).code == entry.code);
  }
  CHECK(app_error_from_code("no_such_code") == std::nullopt);
}

TEST_CASE("published codes keep their numbers") {
  CHECK(static_cast<int>(AppError::busy) == -32001);
  CHECK(info(AppError::not_controller).code == "not_controller");
  CHECK(info(AppError::line_too_long).code == "line_too_long");
  CHECK(static_cast<int>(RpcError::invalid_params) == -32602);
}
