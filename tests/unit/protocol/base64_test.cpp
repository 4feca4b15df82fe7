// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/base64.hpp"

#include <doctest/doctest.h>

#include <random>

using tachy::protocol::Base64Error;
using tachy::protocol::base64_decode;
using tachy::protocol::base64_encode;

namespace {

std::string decoded(std::string_view text) {
  auto result = base64_decode(text);
  REQUIRE(std::holds_alternative<std::string>(result));
  return std::get<std::string>(result);
}

std::string error_of(std::string_view text) {
  auto result = base64_decode(text);
  REQUIRE(std::holds_alternative<Base64Error>(result));
  return std::get<Base64Error>(result).message;
}

}  // namespace

TEST_CASE("base64: the test vectors of RFC 4648 §10") {
  const std::pair<std::string_view, std::string_view> vectors[] = {
      {"", ""},         {"f", "Zg=="},         {"fo", "Zm8="},        {"foo", "Zm9v"},
      {"foob", "Zm9vYg=="}, {"fooba", "Zm9vYmE="}, {"foobar", "Zm9vYmFy"}};
  for (const auto& [plain, encoded] : vectors) {
    CHECK(base64_encode(plain) == encoded);
    CHECK(decoded(encoded) == plain);
  }
}

TEST_CASE("base64: every byte value survives a round trip") {
  std::mt19937 rng(7);
  for (std::size_t n = 0; n < 70; ++n) {
    std::string bytes(n, '\0');
    for (auto& b : bytes) b = static_cast<char>(rng() & 0xff);
    CHECK(decoded(base64_encode(bytes)) == bytes);
  }
}

TEST_CASE("base64: non-canonical or corrupt text is refused with where and why") {
  CHECK(error_of("Zm9").find("multiple of 4") != std::string::npos);
  CHECK(error_of("Zm9v\nYmFy").find("multiple of 4") != std::string::npos);
  CHECK(error_of("Zm-v").find("offset 2") != std::string::npos);
  CHECK(error_of("Zm=vYmFy").find("padding only at the end") != std::string::npos);
  CHECK(error_of("Zg=a").find("offset 2") != std::string::npos);
  CHECK(error_of("Zh==").find("padding bits") != std::string::npos);  // 'h' leaves a 1 bit after "f"
  CHECK(error_of(std::string_view("Zg\0=", 4)).find("byte 0x00") != std::string::npos);
}
