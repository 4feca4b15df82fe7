// SPDX-License-Identifier: Apache-2.0
// cad.info pages a large model's polygons (PROTOCOL.md §4.9): no answer nears
// the connection's output queue, whatever `polygons` asks for, and paging
// with next_polygon lists every polygon exactly once.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "daemon_fixture.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::expect_ok;

namespace {

/// n random triangles in a 100 m cube, none coplanar with another: n polygons.
std::string random_triangles_obj(std::size_t n) {
  std::mt19937_64 rng(20261224);
  std::uniform_real_distribution<double> coordinate(0.0, 100.0);
  std::string obj;
  for (std::size_t i = 0; i < 3 * n; ++i) {
    fmt::format_to(std::back_inserter(obj), "v {:.9f} {:.9f} {:.9f}\n", coordinate(rng), coordinate(rng),
                   coordinate(rng));
  }
  for (std::size_t i = 0; i < n; ++i) fmt::format_to(std::back_inserter(obj), "f {} {} {}\n", 3 * i + 1, 3 * i + 2, 3 * i + 3);
  return obj;
}

}  // namespace

TEST_CASE("cad.info of 100 000 polygons answers every page and lists each polygon once") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  std::filesystem::create_directories(daemon.journal_dir());
  const auto path = daemon.journal_dir() / "random.obj";
  std::ofstream(path, std::ios::binary) << random_triangles_obj(100'000);
  const auto loaded = expect_ok(client->call("cad.load", {{"path", path.string()}}, 120s));
  const auto polygon_count = loaded["polygon_count"].get<std::size_t>();
  REQUIRE(polygon_count > 90'000);

  std::vector<int> seen(polygon_count, 0);
  nlohmann::json from = 0;
  int pages = 0;
  std::size_t largest_page_bytes = 0;
  while (!from.is_null()) {
    const auto page = expect_ok(client->call("cad.info", {{"polygons", 13'000}, {"from_polygon", from}}, 30s));
    ++pages;
    largest_page_bytes = std::max(largest_page_bytes, page.dump().size());
    REQUIRE(page["polygons_listed"] == page["polygons"].size());
    REQUIRE_FALSE(page["polygons"].empty());
    CHECK(page["polygons"][0]["id"] == from);
    for (const auto& polygon : page["polygons"]) ++seen[polygon["id"].get<std::size_t>()];
    from = page["next_polygon"];
  }
  CHECK(std::count(seen.begin(), seen.end(), 1) == static_cast<std::ptrdiff_t>(polygon_count));
  CHECK(pages > 1);
  CHECK(largest_page_bytes < 1024 * 1024);  // far below the 4 MiB output queue
  CHECK(expect_ok(client->call("system.ping"))["pong"] == true);

  // A page past the end is empty, and polygons: 0 lists none.
  const auto past = expect_ok(client->call("cad.info", {{"from_polygon", polygon_count + 5}}));
  CHECK(past["polygons"].empty());
  CHECK(past["next_polygon"].is_null());
  const auto none = expect_ok(client->call("cad.info", {{"polygons", 0}}));
  CHECK(none["polygons"].empty());
  CHECK(none["polygon_count"] == polygon_count);
  std::filesystem::remove(path);
}
