// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_check_shot.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include "corner_test_world.hpp"
#include "tachy/core/corner_procedure.hpp"
#include "tachy/core/corner_support_plan.hpp"

using namespace tachy;
using core::CornerMethod;
using corner_test::World;

namespace {

/// Runs a procedure to its end; `check_reading` changes what the check shot
/// reads (the other shots read the world as it is).
core::CornerStep run_with_check(
    const core::CornerOptions& o, const World& w,
    const std::function<std::optional<core::CornerObservation>(std::optional<core::CornerObservation>)>&
        check_reading) {
  auto created = core::CornerProcedure::create(o);
  REQUIRE(std::holds_alternative<core::CornerProcedure>(created));
  auto& p = std::get<core::CornerProcedure>(created);
  for (int guard = 0; guard < 1000; ++guard) {
    auto step = p.next();
    if (auto* req = std::get_if<core::CornerRequest>(&step)) {
      const auto reading = w.shoot(req->direction);
      p.feed(req->role == core::CornerShotRole::check ? check_reading(reading) : reading);
      continue;
    }
    return step;
  }
  FAIL("the procedure did not end");
  return core::CornerFailure{};
}

/// The facet next to the corner of the kink test: its width along the
/// horizontal edge and its slope away from the station.
constexpr double kKink_m = 0.015;
constexpr double kSlope = 0.4;

std::optional<core::CornerObservation> unchanged(std::optional<core::CornerObservation> r) { return r; }

/// Face position (u from the vertical edge, v from the horizontal one) of a reading.
Eigen::Vector2d on_plate(const World& w, const core::CornerObservation& o) {
  const Eigen::Vector3d p = geometry::xyz_from_polar({o.hz_rad, o.v_rad, o.distance_m}) - w.ip();
  return {p.dot(w.u_axis()), p.dot(w.v_axis())};
}

const core::IntegrityCheck& fit_at_corner_of(const core::CornerResult& r) {
  const auto* c = r.integrity.find("fit_at_corner");
  REQUIRE(c != nullptr);
  return *c;
}

}  // namespace

TEST_CASE("the plain line's check shot lies on its line next to the corner and passes on a planar face") {
  for (const double incidence : {std::numbers::pi / 2, std::numbers::pi / 4}) {
    World w;
    w.incidence_rad = incidence;
    w.sigma_d_m = 0.75e-3;
    const auto o = corner_test::options_for(CornerMethod::support_line, w);
    auto created = core::CornerProcedure::create(o);
    REQUIRE(std::holds_alternative<core::CornerProcedure>(created));
    // Probes, edges, supports and the check shot.
    CHECK(std::get<core::CornerProcedure>(created).expected_shots() == 5 + core::kDefaultLineSupports + 1);
    const auto step = corner_test::run(o, w);
    REQUIRE(std::holds_alternative<core::CornerResult>(step));
    const auto& r = std::get<core::CornerResult>(step);
    CHECK(r.integrity.good());
    CHECK(r.shots.size() == 5 + core::kDefaultLineSupports + 1);
    REQUIRE(r.shots.back().role == core::CornerShotRole::check);
    REQUIRE(r.shots.back().observation);
    // One footprint radius (2.5 mm at 10 m) from the horizontal edge, as the
    // supports; from the vertical edge that radius stretched as the face is
    // foreshortened along it (1/sin of the incidence on this plate).
    const Eigen::Vector2d at = on_plate(w, *r.shots.back().observation);
    INFO("incidence " << incidence << ": check shot at u " << at.x() << ", v " << at.y());
    CHECK(at.x() == doctest::Approx(2.5e-3 / std::sin(incidence)).epsilon(0.02));
    CHECK(at.y() == doctest::Approx(2.5e-3).epsilon(0.02));
    for (const auto i : r.support_indices) {
      CHECK(on_plate(w, *r.shots[i].observation).y() == doctest::Approx(at.y()).epsilon(0.02));
      CHECK(r.shots[i].role == core::CornerShotRole::support);
    }
    const auto& check = fit_at_corner_of(r);
    CHECK(check.passed());
    // The limit is z·σ with σ at least the shot's own EDM σ.
    CHECK(check.limit >= core::normal_two_sided_limit(o.false_alarm_rate) * w.sigma_d_m);
  }
}

TEST_CASE("the check shot's reading is not in the estimate") {
  World w;
  w.sigma_d_m = 0.75e-3;
  const auto o = corner_test::options_for(CornerMethod::support_line, w);
  // Two copies with the same noise stream.
  const World first = w;
  const World second = w;
  const auto as_is = run_with_check(o, first, unchanged);
  REQUIRE(std::holds_alternative<core::CornerResult>(as_is));
  // The same run with the check shot reading 20 mm long: the point and its
  // covariance are the same to the last bit; the check alone sees the change.
  const auto moved = run_with_check(o, second, [](std::optional<core::CornerObservation> r) {
    if (r) r->distance_m += 20e-3;
    return r;
  });
  REQUIRE(std::holds_alternative<core::CornerFailure>(moved));
  const auto& refusal = std::get<core::CornerFailure>(moved);
  CHECK(refusal.code == "surface_not_planar");
  CHECK(refusal.data["failed"] == nlohmann::json::array({"fit_at_corner"}));
  REQUIRE(refusal.withheld != nullptr);
  const auto& good = std::get<core::CornerResult>(as_is);
  CHECK(refusal.withheld->point == good.point);
  CHECK(refusal.withheld->covariance == good.covariance);
  CHECK(refusal.withheld->support_indices == good.support_indices);
  CHECK(fit_at_corner_of(*refusal.withheld).value ==
        doctest::Approx(fit_at_corner_of(good).value + 20e-3).epsilon(0.1));
}

TEST_CASE("a face that bends between the support line and the corner is refused by the check shot") {
  // A facet next to the corner: from the corner (on the front plane) the face
  // falls back 6 mm over the first 15 mm from the vertical edge, then runs
  // flat. The kink lies nearer the corner than the probes (20–40 mm inside)
  // and every support: they all see the flat part, one line within the noise,
  // and that line extrapolated to the corner lies 6 mm behind it.
  World w;
  w.sigma_d_m = 0.75e-3;
  w.depth = [](double u, double) { return kSlope * std::min(u, kKink_m); };
  auto o = corner_test::options_for(CornerMethod::support_line, w);
  o.seed = 3;
  const auto step = corner_test::run(o, w);
  REQUIRE(std::holds_alternative<core::CornerFailure>(step));
  const auto& refusal = std::get<core::CornerFailure>(step);
  REQUIRE(refusal.withheld != nullptr);
  const auto& r = *refusal.withheld;
  // The premise: no support reading sees the kink, and their fit passes.
  for (const auto i : r.support_indices) CHECK(on_plate(w, *r.shots[i].observation).x() > kKink_m);
  REQUIRE(r.integrity.find("sigma0_ratio") != nullptr);
  CHECK(r.integrity.find("sigma0_ratio")->passed());
  // The corner it withheld is wrong beyond its stated sigma.
  CHECK((r.point - w.ip()).norm() > 3 * r.sigma_m);
  CHECK(refusal.code == "surface_not_planar");
  CHECK(refusal.data["failed"] == nlohmann::json::array({"fit_at_corner"}));
  CHECK(refusal.data["advice"].get<std::string>().find("robust_line") != std::string::npos);
  const auto& check = fit_at_corner_of(r);
  CHECK(check.value > check.limit);
  // The check shot, 2.5 mm from the vertical edge, lies that much in front of the line.
  CHECK(check.value == doctest::Approx(kSlope * (kKink_m - 2.5e-3)).epsilon(0.3));
}

TEST_CASE("a check shot without a return refuses the line") {
  World w;
  const auto step = run_with_check(corner_test::options_for(CornerMethod::support_line, w), w,
                                   [](std::optional<core::CornerObservation>) { return std::nullopt; });
  REQUIRE(std::holds_alternative<core::CornerFailure>(step));
  const auto& refusal = std::get<core::CornerFailure>(step);
  CHECK(refusal.code == "surface_not_planar");
  REQUIRE(refusal.withheld != nullptr);
  CHECK(std::isnan(fit_at_corner_of(*refusal.withheld).value));
}

TEST_CASE("only the plain line with automatic support takes a check shot") {
  World w;
  for (auto m : {CornerMethod::direct, CornerMethod::nearby, CornerMethod::support_point, CornerMethod::support_plane,
                 CornerMethod::robust_line, CornerMethod::robust_plane}) {
    INFO(core::to_string(m));
    const auto step = corner_test::run(corner_test::options_for(m, w), w);
    REQUIRE(std::holds_alternative<core::CornerResult>(step));
    const auto& r = std::get<core::CornerResult>(step);
    CHECK(r.integrity.find("fit_at_corner") == nullptr);
    for (const auto& s : r.shots) CHECK(s.role != core::CornerShotRole::check);
  }
  // The user's own support directions: no face model, no check shot.
  auto o = corner_test::options_for(CornerMethod::support_line, w);
  o.face.reset();
  o.support = {{-0.01, 1.5808}, {-0.03, 1.5808}, {-0.05, 1.5808}};
  const auto step = corner_test::run(o, w);
  REQUIRE(std::holds_alternative<core::CornerResult>(step));
  CHECK(std::get<core::CornerResult>(step).shots.size() == 3);
}

TEST_CASE("on a noisy planar face the check refuses about its false-alarm rate") {
  // 400 lines at n2 (0.75 mm) head-on: at alpha = 0.001 a refusal by the
  // check is expected in 0.4 of them; 3 or more has probability 0.8 %.
  World w;
  w.sigma_d_m = 0.75e-3;
  int refused = 0;
  for (int k = 0; k < 400; ++k) {
    auto o = corner_test::options_for(CornerMethod::support_line, w);
    o.seed = static_cast<std::uint64_t>(k + 1);
    World each = w;
    each.rng.seed(static_cast<std::uint64_t>(1000 + k));
    const auto step = corner_test::run(o, each);
    const auto* r = std::get_if<core::CornerResult>(&step);
    const auto* f = std::get_if<core::CornerFailure>(&step);
    const core::CornerResult* result = r != nullptr ? r : (f != nullptr ? f->withheld.get() : nullptr);
    REQUIRE(result != nullptr);
    if (!fit_at_corner_of(*result).passed()) ++refused;
  }
  CHECK(refused <= 2);
}
