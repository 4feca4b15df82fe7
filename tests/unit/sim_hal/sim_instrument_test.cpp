// SPDX-License-Identifier: Apache-2.0
#include "tachy/sim_hal/sim_instrument.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <boost/asio/io_context.hpp>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "sim_test_scenes.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"
#include "tachy/hal/axis_motion.hpp"
#include "tachy/sim_hal/noise_model.hpp"

using namespace tachy;
using namespace tachy::sim_hal;
using namespace std::chrono_literals;

namespace {

constexpr hal::Timeout kLong = 60s;

// Runs one operation to completion on the io_context, checking the HAL rule
// that the handler is never called from inside the async_* call.
template <typename T, typename Start>
hal::Result<T> run_op(boost::asio::io_context& io, Start start) {
  // Heap storage: g++ 12 misreads an optional<variant> here (-Wfree-nonheap-object).
  std::unique_ptr<hal::Result<T>> out;
  int calls = 0;
  start([&](hal::Result<T> r) {
    ++calls;
    out = std::make_unique<hal::Result<T>>(std::move(r));
  });
  REQUIRE_FALSE(out);
  io.restart();
  io.run();
  REQUIRE(calls == 1);
  return std::move(*out);
}

hal::Result<hal::Measurement> measure(boost::asio::io_context& io, SimInstrument& sim,
                                      hal::EdmMode mode = hal::EdmMode::standard, hal::Timeout timeout = kLong) {
  return run_op<hal::Measurement>(io, [&](auto h) { sim.async_measure(mode, timeout, std::move(h)); });
}

hal::Result<hal::MoveResult> move_to(boost::asio::io_context& io, SimInstrument& sim, double hz, double v,
                                     hal::Timeout timeout = kLong) {
  return run_op<hal::MoveResult>(io, [&](auto h) { sim.async_move_to(hz, v, timeout, std::move(h)); });
}

double seconds(hal::Clock::duration d) { return std::chrono::duration<double>(d).count(); }

struct Stats {
  double mean = 0.0, sigma = 0.0;
};
Stats stats(const std::vector<double>& x) {
  Stats s;
  for (double v : x) s.mean += v;
  s.mean /= static_cast<double>(x.size());
  for (double v : x) s.sigma += (v - s.mean) * (v - s.mean);
  s.sigma = std::sqrt(s.sigma / static_cast<double>(x.size() - 1));
  return s;
}

}  // namespace

TEST_CASE("a wall at a known distance measures within its stated uncertainty") {
  for (const std::string name : {"ms60-like", "thesis-mcs"}) {
    CAPTURE(name);
    const double distance = 80.0;
    boost::asio::io_context io;
    SimInstrument sim(io.get_executor(), test::wall_scene(distance, 0.8, 200.0), builtin_profile(name), {.seed = 11});
    const auto& edm = sim.profile().edm;
    const double u_c = combined_uncertainty({edm.u1_m, edm.u2_ppm * 1e-6}, distance);
    const int n = 2000;
    std::vector<double> d;
    for (int i = 0; i < n; ++i) {
      const auto m = measure(io, sim);
      REQUIRE(m.ok());
      d.push_back(m->distance_m);
    }
    const Stats s = stats(d);
    CHECK(std::abs(s.mean - distance) < 4.0 * u_c / std::sqrt(n));  // mean within 4 standard errors
    CHECK(s.sigma == doctest::Approx(u_c).epsilon(0.06));           // SE of σ is 1.6 %
  }
}

TEST_CASE("averaging and tracking modes change precision and time as profiled") {
  boost::asio::io_context io;
  const InstrumentProfile profile = builtin_profile("ms60-like");
  SimInstrument sim(io.get_executor(), test::wall_scene(30.0), profile, {.seed = 3});
  for (const auto mode : {hal::EdmMode::average, hal::EdmMode::tracking}) {
    const auto& spec = profile.edm.mode(mode);
    const double u_c = spec.noise_factor * combined_uncertainty({2e-3, 2e-6}, 30.0) / std::sqrt(spec.shots);
    std::vector<double> d;
    for (int i = 0; i < 1500; ++i) {
      const auto before = sim.clock().now();
      const auto m = measure(io, sim, mode);
      REQUIRE(m.ok());
      CHECK(m->mode == mode);
      CHECK(m->instrument_duration.count() == doctest::Approx(spec.time_s));
      CHECK(seconds(sim.clock().now() - before) == doctest::Approx(spec.time_s));
      d.push_back(m->distance_m);
    }
    CHECK(stats(d).sigma == doctest::Approx(u_c).epsilon(0.08));
  }
}

TEST_CASE("slew time matches the trapezoid formula") {
  boost::asio::io_context io;
  const InstrumentProfile profile = builtin_profile("ideal");
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), profile);
  const double v_max = profile.servo.hz.max_speed_rad_s, a = profile.servo.hz.acceleration_rad_s2;
  const double settle = profile.servo.settle_time.count();
  auto trapezoid = [&](double angle) {
    angle = std::abs(angle);
    return angle <= v_max * v_max / a ? 2.0 * std::sqrt(angle / a) : 2.0 * v_max / a + (angle - v_max * v_max / a) / v_max;
  };
  struct Case {
    double hz, v, expected_s;
  };
  // From (0, π/2): a long Hz turn, a short V nod, both axes, then across north the short way.
  const std::vector<Case> cases = {
      {3.0, geometry::kPi / 2, trapezoid(3.0) + settle},
      {3.0, geometry::kPi / 2 + 0.1, trapezoid(0.1) + settle},
      {geometry::kTwoPi - 0.2, 1.0,
       std::max(trapezoid(geometry::kTwoPi - 3.2), trapezoid(geometry::kPi / 2 + 0.1 - 1.0)) + settle},
      {0.1, 1.0, trapezoid(0.3) + settle},
      {0.1, 1.0, 0.0},  // already there
  };
  for (const auto& c : cases) {
    const auto before = sim.clock().now();
    const auto r = move_to(io, sim, c.hz, c.v);
    REQUIRE(r.ok());
    CHECK(r->instrument_duration.count() == doctest::Approx(c.expected_s).epsilon(1e-12));
    CHECK(seconds(sim.clock().now() - before) == doctest::Approx(c.expected_s).epsilon(1e-8));
    CHECK(r->reached.hz_rad == doctest::Approx(c.hz).epsilon(1e-15));
    CHECK(r->reached.v_rad == doctest::Approx(c.v).epsilon(1e-15));
  }
}

TEST_CASE("the spherical line of sight is eqn 4.4 and ideal shots hit the true point") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"));
  REQUIRE(move_to(io, sim, 0.3, 1.4).ok());
  const auto pose = sim.true_pointing();
  CHECK((pose.T_world_edm.linear().col(2) - geometry::direction_from_angles(0.3, 1.4)).norm() < 1e-14);
  CHECK(pose.T_world_edm.translation().norm() < 1e-15);
  const auto m = measure(io, sim);
  REQUIRE(m.ok());
  const Eigen::Vector3d p = geometry::xyz_from_polar({m->hz_rad, m->v_rad, m->distance_m});
  CHECK(p.y() == doctest::Approx(10.0).epsilon(1e-12));
}

TEST_CASE("the servo lands with actuator error and the encoder reads with sensor error") {
  InstrumentProfile actuator_only = builtin_profile("ideal");
  actuator_only.angles.actuator_sigma_rad = geometry::rad_from_arcsec(10.0);
  InstrumentProfile sensor_only = builtin_profile("ideal");
  sensor_only.angles.sensor_sigma_rad = geometry::rad_from_arcsec(10.0);
  const int n = 800;
  {
    boost::asio::io_context io;
    SimInstrument sim(io.get_executor(), test::wall_scene(10.0), actuator_only, {.seed = 5});
    std::vector<double> pointing_error;
    for (int i = 0; i < n; ++i) {
      const double hz = 0.5 + 0.001 * (i % 2);
      const auto r = move_to(io, sim, hz, 1.5);
      REQUIRE(r.ok());
      const auto truth = sim.true_pointing();
      CHECK(r->reached.hz_rad == truth.hz_rad);  // a perfect encoder reads the truth
      pointing_error.push_back(geometry::angle_difference(truth.hz_rad, hz));
    }
    const Stats s = stats(pointing_error);
    CHECK(s.sigma == doctest::Approx(geometry::rad_from_arcsec(10.0)).epsilon(0.1));
  }
  {
    boost::asio::io_context io;
    SimInstrument sim(io.get_executor(), test::wall_scene(10.0), sensor_only, {.seed = 5});
    std::vector<double> reading_error;
    for (int i = 0; i < n; ++i) {
      const double v = 1.5 + 0.001 * (i % 2);
      const auto r = move_to(io, sim, 0.5, v);
      REQUIRE(r.ok());
      CHECK(sim.true_pointing().v_rad == doctest::Approx(v).epsilon(1e-15));  // a perfect servo
      reading_error.push_back(r->reached.v_rad - v);
    }
    const Stats s = stats(reading_error);
    CHECK(std::abs(s.mean) < 4.0 * geometry::rad_from_arcsec(10.0) / std::sqrt(n));
    CHECK(s.sigma == doctest::Approx(geometry::rad_from_arcsec(10.0)).epsilon(0.1));
  }
}

TEST_CASE("no target beyond range into open sky or on a dark wall") {
  boost::asio::io_context io;
  InstrumentProfile profile = builtin_profile("ms60-like");
  profile.edm.max_range_m = 100.0;
  {
    SimInstrument sim(io.get_executor(), test::wall_scene(150.0, 0.8, 500.0), profile);
    const auto m = measure(io, sim);
    REQUIRE_FALSE(m.ok());
    CHECK(m.error().code == hal::ErrorCode::no_target);
    CHECK(m.error().message.find("outside the range") != std::string::npos);
    REQUIRE(sim.last_beam_return().has_value());
    CHECK(sim.last_beam_return()->outcome == BeamOutcome::out_of_range);
  }
  {
    SimInstrument sim(io.get_executor(), test::wall_scene(20.0, 0.8, 5.0), profile);
    REQUIRE(move_to(io, sim, 0.0, 0.2).ok());  // up over the wall
    const auto m = measure(io, sim);
    REQUIRE_FALSE(m.ok());
    CHECK(m.error().code == hal::ErrorCode::no_target);
    CHECK(sim.last_beam_return()->outcome == BeamOutcome::no_return);
  }
  {
    SimInstrument sim(io.get_executor(), test::wall_scene(1200.0, 0.05, 500.0), builtin_profile("ms60-like"));
    const auto m = measure(io, sim);
    REQUIRE_FALSE(m.ok());
    CHECK(sim.last_beam_return()->outcome == BeamOutcome::too_weak);
  }
  {
    // Far but bright enough: a valid reading flagged as weak.
    SimInstrument sim(io.get_executor(), test::wall_scene(1500.0, 0.8, 500.0), builtin_profile("ms60-like"));
    const auto m = measure(io, sim);
    REQUIRE(m.ok());
    CHECK((m->flags & hal::quality::kWeakSignal) != 0);
  }
}

TEST_CASE("the same seed gives identical measurement streams") {
  auto run = [](std::uint64_t seed) {
    boost::asio::io_context io;
    SimInstrument sim(io.get_executor(), test::edge_scene(8.0, 9.0), builtin_profile("ms60-like"), {.seed = seed});
    std::vector<double> out;
    for (int i = 0; i < 50; ++i) {
      const auto r = move_to(io, sim, geometry::wrap_two_pi(-0.05 + 0.002 * i), 1.55);
      REQUIRE(r.ok());
      out.push_back(r->reached.hz_rad);
      const auto m = measure(io, sim, i % 2 ? hal::EdmMode::fast : hal::EdmMode::standard);
      REQUIRE(m.ok());
      out.insert(out.end(), {m->hz_rad, m->v_rad, m->distance_m, seconds(m->time)});
    }
    return out;
  };
  const auto a = run(99), b = run(99), c = run(100);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("a scene offset by 1e5 m gives the same results as at the origin") {
  const Eigen::Vector3d offset(1e5, 1e5, 250.0);
  for (const std::string name : {"ideal", "ms60-like"}) {
    CAPTURE(name);
    boost::asio::io_context io;
    SimInstrument near_sim(io.get_executor(), test::edge_scene(6.0, 7.5), builtin_profile(name), {.seed = 8});
    SimInstrument far_sim(io.get_executor(), test::edge_scene(6.0, 7.5, 0.8, 0.8, offset), builtin_profile(name),
                          {.seed = 8});
    CHECK((far_sim.true_station().position_world - offset).norm() == 0.0);
    for (int i = 0; i < 20; ++i) {
      const double hz = geometry::wrap_two_pi(-0.01 + 0.001 * i), v = 1.5 + 0.001 * i;
      const auto a = move_to(io, near_sim, hz, v);
      const auto b = move_to(io, far_sim, hz, v);
      REQUIRE(a.ok());
      REQUIRE(b.ok());
      CHECK(a->reached.hz_rad == b->reached.hz_rad);
      const auto ma = measure(io, near_sim);
      const auto mb = measure(io, far_sim);
      REQUIRE(ma.ok());
      REQUIRE(mb.ok());
      CHECK(std::abs(ma->distance_m - mb->distance_m) < 1e-9);
      CHECK(ma->hz_rad == mb->hz_rad);
      CHECK(ma->v_rad == mb->v_rad);
    }
  }
}

TEST_CASE("a second operation while one is in flight is busy") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ms60-like"));
  std::vector<std::string> events;
  sim.async_measure(hal::EdmMode::standard, kLong, [&](hal::Result<hal::Measurement> r) {
    events.push_back(r.ok() ? "measure ok" : "measure failed");
  });
  CHECK(sim.busy());
  sim.async_angles(kLong, [&](hal::Result<hal::Angles> r) {
    events.push_back(!r.ok() && r.error().code == hal::ErrorCode::busy ? "angles busy" : "angles wrong");
  });
  CHECK(events.empty());  // nothing inline
  io.run();
  CHECK(events == std::vector<std::string>{"measure ok", "angles busy"});
  CHECK_FALSE(sim.busy());
  // A handler may start the next operation.
  bool second = false;
  sim.async_laser(true, kLong, [&](hal::Result<hal::Done> r) {
    REQUIRE(r.ok());
    sim.async_angles(kLong, [&](hal::Result<hal::Angles> a) { second = a.ok(); });
  });
  io.restart();
  io.run();
  CHECK(second);
  CHECK(sim.laser_on());
}

TEST_CASE("stop cancels the operation in flight and then completes") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"));
  const auto start_time = sim.clock().now();
  std::vector<std::string> events;
  sim.async_move_to(3.0, 1.0, kLong, [&](hal::Result<hal::MoveResult> r) {
    events.push_back(!r.ok() && r.error().code == hal::ErrorCode::cancelled ? "move cancelled" : "move wrong");
  });
  sim.async_stop([&](hal::Result<hal::Done> r) { events.push_back(r.ok() ? "stop done" : "stop failed"); });
  CHECK(events.empty());
  io.run();
  CHECK(events == std::vector<std::string>{"move cancelled", "stop done"});
  // Instant mode: the stop came before any simulated time passed.
  CHECK(sim.true_pointing().hz_rad == 0.0);
  CHECK(sim.clock().now() == start_time);
  CHECK_FALSE(sim.busy());
  // Stop with nothing in flight just completes; the instrument works on.
  CHECK(run_op<hal::Done>(io, [&](auto h) { sim.async_stop(std::move(h)); }).ok());
  CHECK(move_to(io, sim, 3.0, 1.0).ok());
}

TEST_CASE("an operation longer than its deadline times out at the deadline") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"));
  auto before = sim.clock().now();
  const auto m = measure(io, sim, hal::EdmMode::standard, 100ms);  // the shot takes 1.5 s
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == hal::ErrorCode::timeout);
  CHECK(sim.clock().now() - before == 100ms);
  // A slew cut off by its deadline stops part-way, on its path.
  before = sim.clock().now();
  const auto r = move_to(io, sim, 3.0, geometry::kPi / 2, 500ms);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == hal::ErrorCode::timeout);
  CHECK(sim.clock().now() - before == 500ms);
  const double hz = sim.true_pointing().hz_rad;
  CHECK(hz > 0.0);
  CHECK(hz < 3.0);
  CHECK(hz == doctest::Approx(0.5 * sim.profile().servo.hz.acceleration_rad_s2 * 0.25));  // still accelerating
  // The late answer never arrives: the next operation gets its own result.
  const auto a = run_op<hal::Angles>(io, [&](auto h) { sim.async_angles(kLong, std::move(h)); });
  REQUIRE(a.ok());
  CHECK(a->hz_rad == hz);
}

TEST_CASE("injected faults stop answering and fail the motors and the link") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"));
  sim.inject_fault(SimFault::stop_answering);
  const auto before = sim.clock().now();
  const auto a = run_op<hal::Angles>(io, [&](auto h) { sim.async_angles(750ms, std::move(h)); });
  REQUIRE_FALSE(a.ok());
  CHECK(a.error().code == hal::ErrorCode::timeout);
  CHECK(sim.clock().now() - before == 750ms);

  sim.inject_fault(SimFault::motor_error);
  const auto r = move_to(io, sim, 1.0, 1.0);
  REQUIRE_FALSE(r.ok());
  CHECK(r.error().code == hal::ErrorCode::motor_error);
  CHECK(sim.true_pointing().hz_rad == 0.0);

  sim.inject_fault(SimFault::link_down);
  const auto m = measure(io, sim);
  REQUIRE_FALSE(m.ok());
  CHECK(m.error().code == hal::ErrorCode::link_down);
  CHECK(run_op<hal::Done>(io, [&](auto h) { sim.async_stop(std::move(h)); }).error().code == hal::ErrorCode::link_down);

  sim.inject_fault(SimFault::none);
  CHECK(measure(io, sim).ok());
}

TEST_CASE("info reports the profile and the simulated flag") {
  boost::asio::io_context io;
  InstrumentProfile profile = builtin_profile("thesis-mcs");
  profile.serial = "T-1";
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), profile);
  const auto info = run_op<hal::InstrumentInfo>(io, [&](auto h) { sim.async_info(kLong, std::move(h)); });
  REQUIRE(info.ok());
  CHECK(info->model == profile.model);
  CHECK(info->serial == "T-1");
  CHECK(info->simulated);
  CHECK(info->capabilities.motorized);
  CHECK(info->capabilities.camera);
  REQUIRE(info->camera.has_value());
  CHECK(info->camera->width_px == profile.camera.intrinsics.width_px);
}

TEST_CASE("capture is not supported without a camera") {
  boost::asio::io_context io;
  InstrumentProfile profile = builtin_profile("ideal");
  profile.camera.enabled = false;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), profile);
  const auto img = run_op<hal::CameraImage>(io, [&](auto h) { sim.async_capture(kLong, std::move(h)); });
  REQUIRE_FALSE(img.ok());
  CHECK(img.error().code == hal::ErrorCode::not_supported);
}

TEST_CASE("capture renders the scene through the telescope camera") {
  boost::asio::io_context io;
  InstrumentProfile profile = builtin_profile("ideal");
  profile.camera.intrinsics = {200.0, 200.0, 32.0, 24.0, 64, 48};  // pixel (32, 24) on the axis
  // The board (bright) covers x < 0; the wall behind (dark) the rest.
  SimInstrument sim(io.get_executor(), test::edge_scene(5.0, 6.0, 0.9, 0.2), profile);
  const auto before = sim.clock().now();
  const auto img = run_op<hal::CameraImage>(io, [&](auto h) { sim.async_capture(kLong, std::move(h)); });
  REQUIRE(img.ok());
  CHECK(seconds(sim.clock().now() - before) == doctest::Approx(profile.camera.capture_time_s));
  REQUIRE(img->pixels.size() == 64u * 48u);
  auto at = [&](int u, int v) { return static_cast<int>(img->pixels[static_cast<std::size_t>(v * 64 + u)]); };
  // Image u grows to the right (world east for Hz = 0): board left, wall right.
  CHECK(at(5, 24) > at(58, 24) + 100);
  const double ambient = profile.camera.ambient;
  CHECK(at(5, 24) == doctest::Approx(255.0 * (ambient + (1 - ambient) * 0.9)).epsilon(0.01));
  // With the laser on, its spot shows up white on the axis.
  REQUIRE(run_op<hal::Done>(io, [&](auto h) { sim.async_laser(true, kLong, std::move(h)); }).ok());
  REQUIRE(move_to(io, sim, geometry::wrap_two_pi(-0.05), geometry::kPi / 2).ok());
  const auto lit = run_op<hal::CameraImage>(io, [&](auto h) { sim.async_capture(kLong, std::move(h)); });
  REQUIRE(lit.ok());
  CHECK(static_cast<int>(lit->pixels[static_cast<std::size_t>(24 * 64 + 32)]) == 255);
}

TEST_CASE("the exemplary DH instrument points off the spherical model") {
  boost::asio::io_context io;
  InstrumentProfile dh = builtin_profile("exemplary-dh");
  dh.angles = {0.0, 0.0};
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), dh);
  REQUIRE(move_to(io, sim, 0.2, 1.5).ok());
  const Eigen::Vector3d axis = sim.true_pointing().T_world_edm.linear().col(2);
  const double off_rad = std::acos(std::clamp(axis.dot(geometry::direction_from_angles(0.2, 1.5)), -1.0, 1.0));
  // Index and axis errors of Tables 4.5/4.6: tens of arc seconds up to milliradians, not degrees.
  CHECK(off_rad > geometry::rad_from_arcsec(1.0));
  CHECK(off_rad < 0.01);
  CHECK(measure(io, sim).ok());
}

TEST_CASE("paced mode delivers after the scaled duration") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"), {.time_scale = 1000.0});
  const auto real_start = std::chrono::steady_clock::now();
  const auto m = measure(io, sim);  // 1.5 s simulated: 1.5 ms of real time
  REQUIRE(m.ok());
  CHECK(std::chrono::steady_clock::now() - real_start >= 1400us);
  CHECK(seconds(sim.clock().now()) == doctest::Approx(1.5));
}

TEST_CASE("invalid construction is rejected") {
  boost::asio::io_context io;
  CHECK_THROWS_AS(SimInstrument(io.get_executor(), nullptr, builtin_profile("ideal")), std::invalid_argument);
  CHECK_THROWS_AS(SimInstrument(io.get_executor(), test::wall_scene(1.0), builtin_profile("ideal"), {.time_scale = -1.0}),
                  std::invalid_argument);
}

TEST_CASE("noise that makes a distance negative or infinite is the instrument's error, not a reading") {
  // Within the profile's ranges: σ = 1000 m on a wall at 1 m gives negative draws.
  auto wide = builtin_profile("ms60-like");
  wide.edm.u1_m = 1000.0;
  wide.edm.min_range_m = 0.1;
  // Built in code past every range: u1 = 6e307 m keeps every mode's σ finite
  // (2.5 × for tracking; an infinite one the instrument refuses to describe,
  // below), but the noise computed from it overflows to ±inf.
  auto overflowing = builtin_profile("ms60-like");
  overflowing.edm.u1_m = 6e307;
  auto infinite = overflowing;
  infinite.edm.standard.noise_factor = 1e300;
  {
    boost::asio::io_context io;
    CHECK_THROWS_AS(SimInstrument(io.get_executor(), test::wall_scene(1.0), infinite), std::invalid_argument);
  }
  for (const auto& profile : {wide, overflowing}) {
    boost::asio::io_context io;
    SimInstrument sim(io.get_executor(), test::wall_scene(1.0, 0.8, 200.0), profile, {.seed = 3});
    int faults = 0;
    for (int i = 0; i < 40; ++i) {
      const auto m = measure(io, sim);
      if (m.ok()) {
        CHECK(std::isfinite(m->distance_m));
        CHECK(m->distance_m >= 0.0);
      } else {
        CHECK(m.error().code == hal::ErrorCode::instrument_fault);
        CHECK(m.error().message.find("EDM reading unusable") != std::string::npos);
        ++faults;
      }
    }
    CHECK(faults > 0);
  }
}

namespace {

hal::Result<hal::MoveResult> change_face(boost::asio::io_context& io, SimInstrument& sim,
                                         hal::Timeout timeout = kLong) {
  return run_op<hal::MoveResult>(io, [&](auto h) { sim.async_change_face(timeout, std::move(h)); });
}

}  // namespace

TEST_CASE("a face change turns to Hz + pi and 2 pi - V in the slew time and back again") {
  boost::asio::io_context io;
  const InstrumentProfile profile = builtin_profile("ideal");
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), profile);
  REQUIRE(move_to(io, sim, 0.3, 1.2).ok());
  const auto face_one = measure(io, sim);
  REQUIRE(face_one.ok());
  const auto before = sim.clock().now();
  const auto turned = change_face(io, sim);
  REQUIRE(turned.ok());
  CHECK(turned->reached.hz_rad == doctest::Approx(0.3 + geometry::kPi).epsilon(1e-15));
  CHECK(turned->reached.v_rad == doctest::Approx(geometry::kTwoPi - 1.2).epsilon(1e-15));
  // Hz half a turn; the telescope transits through the zenith, 2·V.
  const double expected_s = hal::slew_time_s(profile.servo, geometry::kPi, 2 * 1.2);
  CHECK(turned->instrument_duration.count() == doctest::Approx(expected_s).epsilon(1e-12));
  CHECK(seconds(sim.clock().now() - before) == doctest::Approx(expected_s).epsilon(1e-8));
  // An ideal instrument shoots the same point in face II (eqn. 4.4 holds there too).
  const auto face_two = measure(io, sim);
  REQUIRE(face_two.ok());
  const Eigen::Vector3d p1 = geometry::xyz_from_polar({face_one->hz_rad, face_one->v_rad, face_one->distance_m});
  const Eigen::Vector3d p2 = geometry::xyz_from_polar({face_two->hz_rad, face_two->v_rad, face_two->distance_m});
  CHECK((p1 - p2).norm() < 1e-9);
  const auto back = change_face(io, sim);
  REQUIRE(back.ok());
  CHECK(back->reached.hz_rad == doctest::Approx(0.3).epsilon(1e-12));
  CHECK(back->reached.v_rad == doctest::Approx(1.2).epsilon(1e-12));
}

TEST_CASE("the exemplary DH instrument's face II line of sight is not face I's") {
  boost::asio::io_context io;
  InstrumentProfile dh = builtin_profile("exemplary-dh");
  dh.angles = {0.0, 0.0};
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), dh);
  REQUIRE(move_to(io, sim, 0.2, 1.5).ok());
  const Eigen::Vector3d one = sim.true_pointing().T_world_edm.linear().col(2);
  REQUIRE(change_face(io, sim).ok());
  const Eigen::Vector3d two = sim.true_pointing().T_world_edm.linear().col(2);
  const double apart_rad = std::acos(std::clamp(one.dot(two), -1.0, 1.0));
  CHECK(apart_rad > geometry::rad_from_arcsec(1.0));
  CHECK(apart_rad < 0.01);
  CHECK(measure(io, sim).ok());
}

TEST_CASE("a face change keeps the busy, stop and fault rules of a positioning") {
  boost::asio::io_context io;
  SimInstrument sim(io.get_executor(), test::wall_scene(10.0), builtin_profile("ideal"));
  REQUIRE(move_to(io, sim, 0.3, 1.2).ok());
  std::vector<std::string> events;
  sim.async_change_face(kLong, [&](hal::Result<hal::MoveResult> r) {
    events.push_back(!r.ok() && r.error().code == hal::ErrorCode::cancelled ? "face cancelled" : "face wrong");
  });
  sim.async_change_face(kLong, [&](hal::Result<hal::MoveResult> r) {
    events.push_back(!r.ok() && r.error().code == hal::ErrorCode::busy ? "second busy" : "second wrong");
  });
  sim.async_stop([&](hal::Result<hal::Done> r) { events.push_back(r.ok() ? "stop done" : "stop failed"); });
  io.restart();
  io.run();
  CHECK(events == std::vector<std::string>{"second busy", "face cancelled", "stop done"});
  // Instant mode: the stop found the axes where they were.
  CHECK(sim.true_pointing().hz_rad == doctest::Approx(0.3));
  // A deadline shorter than the half turn times out; a servo fault is reported.
  const auto late = change_face(io, sim, 100ms);
  REQUIRE_FALSE(late.ok());
  CHECK(late.error().code == hal::ErrorCode::timeout);
  sim.inject_fault(SimFault::motor_error);
  const auto broken = change_face(io, sim);
  REQUIRE_FALSE(broken.ok());
  CHECK(broken.error().code == hal::ErrorCode::motor_error);
}
