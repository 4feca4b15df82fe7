// SPDX-License-Identifier: Apache-2.0
// GeoComInstrument against a scripted instrument (scripted_instrument.hpp):
// what real instruments do that the emulator does not — use the whole wait
// they were asked for and then answer "no distance", answer 8704 after their
// positioning timeout, end lines with another terminator.
#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <numbers>
#include <string>

#include "scripted_instrument.hpp"
#include "tachy/geocom/model_figures.hpp"
#include "tachy/geocom/positioning_timeout.hpp"
#include "tachy/geocom/return_codes.hpp"

using namespace tachy;
using namespace tachy::geocom;
using namespace tachy::geocom::test;
using namespace std::chrono_literals;

namespace {

hal::Result<hal::Measurement> measure(ScriptedInstrument& s, hal::EdmMode mode, std::chrono::milliseconds deadline) {
  return s.await<hal::Measurement>([&](auto h) { s.instrument->async_measure(mode, deadline, h); }, deadline + 2000ms);
}

hal::Result<hal::MoveResult> move(ScriptedInstrument& s, double hz, double v, std::chrono::milliseconds deadline) {
  return s.await<hal::MoveResult>([&](auto h) { s.instrument->async_move_to(hz, v, deadline, h); }, deadline + 2000ms);
}

/// The instrument answers every TMC_GetFullMeas with 12.5 m; the shot must report it.
void shoot_at_12_5_m(ScriptedInstrument& s, hal::EdmMode mode) {
  s.always(2167, {0, "0.5,1.5,0,0,0,0,12.5,0"});
  auto m = measure(s, mode, 5000ms);
  REQUIRE(m.ok());
  CHECK(m->distance_m == doctest::Approx(12.5));
}

double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

TEST_CASE("an instrument that uses its whole distance wait and then answers 1285 ends in no_target, asked once") {
  // The attempt timeout must exceed the wait asked of the instrument plus
  // the link: otherwise this answer arrives just after the timeout, is
  // discarded as stale and the request is sent again. The distance class
  // timeout shorter than the deadline, as with the defaults (30 s against
  // the daemon's 69 s).
  GeoComOptions o = fast_options();
  o.channel.timeouts.distance = 2000ms;
  ScriptedInstrument s(o);
  Answer full_wait_no_distance{grc::kTmcAngleOk, "0.5,1.5,0,0,0,0,0,0"};
  full_wait_no_distance.full_wait = true;
  full_wait_no_distance.delay = 50ms;  // the reply's own time on the line
  s.always(2167, full_wait_no_distance);
  const auto started = std::chrono::steady_clock::now();
  auto m = measure(s, hal::EdmMode::standard, 5000ms);
  const double took_s = seconds_since(started);
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == hal::ErrorCode::no_target);
  REQUIRE(m.error().instrument_code.has_value());
  CHECK(m.error().instrument_code->value == 1285);
  const auto reads = s.received(2167);
  REQUIRE(reads.size() == 1);  // no request re-sent
  const double wait_s = std::stod(reads[0].params[0]) / 1000.0;
  CHECK(wait_s > 1.0);  // a real wait was asked for
  CHECK(took_s < wait_s + 5.0);
  CHECK(s.instrument->channel().stats().timeouts == 0);
  CHECK(s.instrument->channel().stats().stale_replies == 0);
  CHECK(s.instrument->channel().stats().retries == 0);
}

TEST_CASE("the distance wait asked of the instrument leaves the link its allowance before the deadline") {
  GeoComOptions o = fast_options();
  o.channel.timeouts.distance = 60000ms;  // the class figure does not cap the wait below the deadline's
  ScriptedInstrument s(o);
  s.always(2167, {grc::kTmcAngleOk, "0.5,1.5,0,0,0,0,0,0"});
  auto m = measure(s, hal::EdmMode::standard, 3000ms);
  REQUIRE_FALSE(m.ok());
  const auto reads = s.received(2167);
  REQUIRE(reads.size() == 1);
  const auto wait_ms = std::stoll(reads[0].params[0]);
  const auto allowance = o.channel.timeouts.link_allowance.count();
  CHECK(wait_ms > 0);
  CHECK(wait_ms <= 3000 - allowance);
}

TEST_CASE("a distance read answered damaged is sent again at once, the instrument being done with it") {
  ScriptedInstrument s;
  s.next(2167, {grc::kComCantDecodeReq, "", 0ms, false, false, grc::kComCantDecodeReq});
  s.always(2167, {0, "0.5,1.5,0,0,0,0,12.5,0"});
  auto m = measure(s, hal::EdmMode::standard, 5000ms);
  REQUIRE(m.ok());
  CHECK(m->distance_m == doctest::Approx(12.5));
  CHECK(s.received(2167).size() == 2);
  CHECK(s.instrument->channel().stats().timeouts == 0);
}

TEST_CASE("1288 from the distance read is no distance: no_target, never a distance of 0") {
  ScriptedInstrument s;
  s.always(2167, {grc::kTmcAngleNotFullCorr, "0.5,1.5,0,0,0,0,0.000000000000000,0"});
  auto m = measure(s, hal::EdmMode::standard, 5000ms);
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == hal::ErrorCode::no_target);
  CHECK(m.error().instrument_code->value == 1288);
  CHECK(s.received(2167).size() == 1);
}

TEST_CASE("fast shoots the reflectorless single program on TPS1200, never IR Fast") {
  ScriptedInstrument s;
  shoot_at_12_5_m(s, hal::EdmMode::fast);
  const auto set = s.received(2020);
  REQUIRE(set.size() == 1);
  CHECK(set[0].params == std::vector<std::string>{"5"});
}

TEST_CASE("the positioning timeout is set on connect from the servo limits and bounds the attempt") {
  ScriptedInstrument s;
  s.always(9027, {0, ""});
  auto moved = move(s, 1.0, 1.5, 5000ms);
  REQUIRE(moved.ok());
  const auto set = s.received(9011);
  REQUIRE(set.size() == 1);
  REQUIRE(set[0].params.size() == 2);
  const AutTimeouts expected = aut_timeouts_for(model_figures("TCRP1201+").servo);
  CHECK(std::stod(set[0].params[0]) == doctest::Approx(expected.hz_s));
  CHECK(std::stod(set[0].params[1]) == doctest::Approx(expected.v_s));
  // Sent before the first positioning, once per connection.
  CHECK(s.log.back().rpc == 9027);
  REQUIRE(move(s, 2.0, 1.5, 5000ms).ok());
  CHECK(s.received(9011).size() == 1);
}

TEST_CASE("8704 after the instrument's positioning timeout is reported as a positioning timeout") {
  ScriptedInstrument s;
  s.always(9027, {grc::kAutTimeout, "", 100ms});
  auto moved = move(s, 1.0, 1.5, 5000ms);
  REQUIRE_FALSE(moved.ok());
  CHECK(moved.error().code == hal::ErrorCode::timeout);
  CHECK(moved.error().code != hal::ErrorCode::motor_error);
  REQUIRE(moved.error().instrument_code.has_value());
  CHECK(moved.error().instrument_code->value == 8704);
  CHECK(moved.error().message.find("positioning timeout") != std::string::npos);
  CHECK(s.received(9027).size() == 1);
}

TEST_CASE("AUT timeouts follow the servo and stay within 7 to 60 s") {
  hal::ServoModel fast_servo;
  fast_servo.hz = {10.0, 50.0};
  fast_servo.v = {10.0, 50.0};
  const auto quick = aut_timeouts_for(fast_servo);
  CHECK(quick.hz_s == doctest::Approx(kAutTimeoutMinS));
  CHECK(quick.v_s == doctest::Approx(kAutTimeoutMinS));
  hal::ServoModel slow_servo;
  slow_servo.hz = {0.1, 0.1};
  slow_servo.v = {0.1, 0.1};
  const auto slow = aut_timeouts_for(slow_servo);
  CHECK(slow.hz_s == doctest::Approx(kAutTimeoutMaxS));
  const auto tps1200 = aut_timeouts_for(model_figures("TCRP1201+").servo);
  // 50 gon/s: a full Hz turn alone takes 8 s, more than the power-on 7 s.
  CHECK(tps1200.hz_s > 2.0 * 2.0 * std::numbers::pi / (50.0 * std::numbers::pi / 200.0));
  CHECK(tps1200.hz_s <= kAutTimeoutMaxS);
  CHECK(tps1200.longest().count() == static_cast<long long>(std::ceil(std::max(tps1200.hz_s, tps1200.v_s) * 1000.0)));
}

TEST_CASE("replies ended by CR alone or LF alone are read like CR LF") {
  for (const std::string terminator : {"\r", "\n", "\r\n"}) {
    CAPTURE(terminator.size());
    ScriptedInstrument s;
    s.terminator = terminator;
    s.always(2107, {0, "0.25,1.5"});
    auto a = s.await<hal::Angles>([&](auto h) { s.instrument->async_angles(3000ms, h); }, 5000ms);
    REQUIRE(a.ok());
    CHECK(a->hz_rad == doctest::Approx(0.25));
    CHECK(s.instrument->channel().stats().timeouts == 0);
  }
}

TEST_CASE("the trace tells each operation's start, end, the wait asked and a give-up") {
  ScriptedInstrument s;
  s.always(2167, {grc::kTmcAngleOk, "0.5,1.5,0,0,0,0,0,0"});
  REQUIRE_FALSE(measure(s, hal::EdmMode::standard, 3000ms).ok());
  CHECK(s.trace.noted("operation measure #1 begins"));
  CHECK(s.trace.noted("asking the instrument to wait up to"));
  CHECK(s.trace.noted("operation measure #1 ends after"));
  CHECK(s.trace.noted("no_target"));
  s.always(2107, {grc::kComCantDecodeReq, "", 0ms, false, false, grc::kComCantDecodeReq});
  auto a = s.await<hal::Angles>([&](auto h) { s.instrument->async_angles(3000ms, h); }, 5000ms);
  REQUIRE_FALSE(a.ok());
  CHECK(s.trace.noted("giving up on TMC_GetAngle5"));
}

TEST_CASE("ATR and LOCK are switched off once per connection before the first shot") {
  ScriptedInstrument s;
  shoot_at_12_5_m(s, hal::EdmMode::standard);
  const auto atr = s.received(18005);
  const auto lock = s.received(18007);
  REQUIRE(atr.size() == 1);
  REQUIRE(lock.size() == 1);
  CHECK(atr[0].params == std::vector<std::string>{"0"});
  CHECK(lock[0].params == std::vector<std::string>{"0"});
  const auto shots = s.received(2008);
  REQUIRE_FALSE(shots.empty());
  CHECK(atr[0].at < shots[0].at);
  CHECK(lock[0].at < shots[0].at);
  shoot_at_12_5_m(s, hal::EdmMode::standard);
  CHECK(s.received(18005).size() == 1);
  CHECK(s.received(18007).size() == 1);
}

TEST_CASE("an instrument without ATR (GRC_NOT_IMPL) or without the AUS calls (3081) still measures and moves") {
  for (const int rc : {grc::kNotImpl, grc::kComProcUnavail}) {
    CAPTURE(rc);
    ScriptedInstrument s;
    s.always(18005, {rc, ""});
    s.always(18007, {rc, ""});
    shoot_at_12_5_m(s, hal::EdmMode::standard);
    REQUIRE(move(s, 0.5, 1.5, 5000ms).ok());
  }
}

TEST_CASE("a refused ATR switch for another reason ends the operation with the instrument's code") {
  ScriptedInstrument s;
  s.always(18005, {grc::kIvParam, ""});
  auto m = measure(s, hal::EdmMode::standard, 5000ms);
  REQUIRE_FALSE(m.ok());
  REQUIRE(m.error().instrument_code.has_value());
  CHECK(m.error().instrument_code->value == grc::kIvParam);
  CHECK(s.received(2008).empty());
}

TEST_CASE("a face change sends AUT_ChangeFace with ATR off and reports the angles read in the new face") {
  ScriptedInstrument s;
  s.always(9028, {0, ""});
  s.always(2107, {0, "3.6415926,4.9831853"});
  auto turned = s.await<hal::MoveResult>([&](auto h) { s.instrument->async_change_face(5000ms, h); }, 7000ms);
  REQUIRE(turned.ok());
  const auto sent = s.received(9028);
  REQUIRE(sent.size() == 1);
  // PosMode (the driver's, normal by default), ATRMode 0 (conventional positioning), the dummy 0.
  CHECK(sent[0].params == std::vector<std::string>{"0", "0", "0"});
  // The target is the instrument's own: `reached` is what it reads there.
  CHECK(turned->reached.hz_rad == doctest::Approx(3.6415926));
  CHECK(turned->reached.v_rad == doctest::Approx(4.9831853));
  CHECK(s.log.back().rpc == 2107);
  // Like any positioning: the AUT timeout was set on connect first.
  CHECK(s.received(9011).size() == 1);
}

TEST_CASE("a face change the instrument does not finish in its AUT timeout is a positioning timeout") {
  ScriptedInstrument s;
  s.always(9028, {grc::kAutTimeout, "", 100ms});
  auto turned = s.await<hal::MoveResult>([&](auto h) { s.instrument->async_change_face(5000ms, h); }, 7000ms);
  REQUIRE_FALSE(turned.ok());
  CHECK(turned.error().code == hal::ErrorCode::timeout);
  REQUIRE(turned.error().instrument_code.has_value());
  CHECK(turned.error().instrument_code->value == 8704);
  CHECK(turned.error().message.find("AUT_ChangeFace") != std::string::npos);
  CHECK(s.received(2107).empty());
}
