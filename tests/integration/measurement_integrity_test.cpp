// SPDX-License-Identifier: Apache-2.0
// instrument.measure answers every reading with its verdict: a reading the
// instrument flagged (tilt beyond the compensator, accuracy not guaranteed)
// is journalled and answered — it was measured — but with verdict failed and
// advice, never as good.
#include <doctest/doctest.h>

#include "scripted_daemon.hpp"
#include "tachy/hal/types.hpp"

using namespace tachy;
using testing::ScriptedDaemon;

namespace {

nlohmann::json ok(const protocol_client::CallResult& r) {
  REQUIRE(std::holds_alternative<nlohmann::json>(r));
  return std::get<nlohmann::json>(r);
}

}  // namespace

TEST_CASE("a flagged reading is journalled and answered with verdict failed and advice") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  ok(client->call("control.acquire"));

  const auto good = ok(client->call("instrument.measure"));
  CHECK(good["integrity"]["verdict"] == "good");
  CHECK_FALSE(good.contains("advice"));

  daemon.flag_next_measurement(hal::quality::kNoFullCorrection);
  const auto tilted = ok(client->call("instrument.measure"));
  CHECK(tilted["integrity"]["verdict"] == "failed");
  CHECK(tilted["integrity"]["failed"] == nlohmann::json::array({"tilt_compensated"}));
  CHECK(tilted["advice"].get<std::string>().find("level it") != std::string::npos);
  CHECK(tilted["flags"] == nlohmann::json::array({"no_full_correction"}));
  // Journalled like any other reading: nothing that was measured is lost.
  const auto listed = ok(client->call("journal.list", {{"limit", 10}}));
  CHECK(listed.dump().find("no_full_correction") != std::string::npos);
}

TEST_CASE("a two-face mean with a flagged reading in either face is answered with verdict failed") {
  ScriptedDaemon daemon;
  auto client = daemon.connect();
  ok(client->call("control.acquire"));

  const auto good = ok(client->call("instrument.measure", {{"faces", 2}}));
  CHECK(good["integrity"]["verdict"] == "good");
  CHECK_FALSE(good.contains("advice"));

  daemon.flag_next_measurement(hal::quality::kNoFullCorrection);  // the face I shot
  const auto tilted = ok(client->call("instrument.measure", {{"faces", 2}}));
  CHECK(tilted["face_readings"][0]["integrity"]["verdict"] == "failed");
  CHECK(tilted["face_readings"][1]["integrity"]["verdict"] == "good");
  CHECK(tilted["integrity"]["verdict"] == "failed");
  CHECK(tilted["integrity"]["failed"] == nlohmann::json::array({"tilt_compensated"}));
  CHECK(tilted["advice"].get<std::string>().find("level it") != std::string::npos);
}
