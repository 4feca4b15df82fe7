// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_procedure.hpp"

#include <doctest/doctest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "corner_test_world.hpp"

using namespace tachy;
using core::CornerMethod;
using corner_test::World;

namespace {

core::CornerResult result_of(const core::CornerStep& step) {
  if (auto* f = std::get_if<core::CornerFailure>(&step)) FAIL_CHECK(f->code << ": " << f->message);
  REQUIRE(std::holds_alternative<core::CornerResult>(step));
  return std::get<core::CornerResult>(step);
}

double error_of(const core::CornerStep& step, const World& w) { return (result_of(step).point - w.ip()).norm(); }

/// Depth behind the face of a fillet of radius r along the top edge only.
std::function<double(double, double)> top_edge_fillet(double r) {
  return [r](double, double v) {
    const double q = std::max(r - v, 0.0);
    // q = r: with an FMA (aarch64) r·r − q·q can come out just below 0.
    return r - std::sqrt(std::max(r * r - q * q, 0.0));
  };
}

}  // namespace

TEST_CASE("every method finds the corner of a noise-free planar face head-on") {
  World w;
  CHECK(error_of(corner_test::run(corner_test::options_for(CornerMethod::direct, w), w), w) < 1e-9);
  // Nearby: the nearby point, 2.5 mm from the corner (Table 5.3), is moved
  // back to the corner along the face the probes saw; the thesis' point is kept.
  const auto nearby = result_of(corner_test::run(corner_test::options_for(CornerMethod::nearby, w), w));
  CHECK((nearby.point - w.ip()).norm() < 1e-8);
  CHECK((nearby.uncorrected_point - w.ip()).norm() == doctest::Approx(2.5e-3).epsilon(1e-3));
  CHECK(nearby.integrity.good());
  CHECK(nearby.integrity.find("depth_step_nearby") != nullptr);
  // Support point head-on: only the sphere-versus-plane range difference.
  CHECK(error_of(corner_test::run(corner_test::options_for(CornerMethod::support_point, w), w), w) < 1e-6);
  for (auto m : {CornerMethod::support_line, CornerMethod::support_plane, CornerMethod::robust_line,
                 CornerMethod::robust_plane}) {
    INFO(core::to_string(m));
    CHECK(error_of(corner_test::run(corner_test::options_for(m, w), w), w) < 1e-8);
  }
}

TEST_CASE("at 0.25 pi the support point keeps the systematic error the thesis reports and lines and planes do not") {
  World w;
  w.incidence_rad = std::numbers::pi / 4;
  // Table 5.4 (n1, planar, 0.25 pi): support point 1.25e-3 m, line 2.8e-7, plane 6.4e-9.
  const auto support_point = corner_test::run(corner_test::options_for(CornerMethod::support_point, w), w);
  CHECK(error_of(support_point, w) == doctest::Approx(1.25e-3).epsilon(0.01));
  // ... and says so: without noise, the stated sigma is that error (the Type B
  // term of eqn. 5.2's range difference, seen by the probes).
  CHECK(result_of(support_point).sigma_m == doctest::Approx(error_of(support_point, w)).epsilon(1e-4));
  for (auto m : {CornerMethod::support_plane, CornerMethod::robust_plane}) {
    INFO(core::to_string(m));
    CHECK(error_of(corner_test::run(corner_test::options_for(m, w), w), w) < 1e-8);
  }
  // Lines: shots at one V lie lower the farther they are, so the line dips
  // slightly across the ray; Table 5.4 shows the same residue (2.8e-7 m).
  for (auto m : {CornerMethod::support_line, CornerMethod::robust_line}) {
    INFO(core::to_string(m));
    CHECK(error_of(corner_test::run(corner_test::options_for(m, w), w), w) < 1e-5);
  }
}

TEST_CASE("support shots stay inside the face and within their region") {
  World w;
  w.incidence_rad = std::numbers::pi / 4;
  for (auto m : {CornerMethod::support_plane, CornerMethod::robust_plane}) {
    auto o = corner_test::options_for(m, w);
    const auto r = result_of(corner_test::run(o, w));
    const double radius = m == CornerMethod::support_plane ? o.roi_radius_m : o.neighbourhood_radius_m;
    const double clearance = (m == CornerMethod::support_plane ? 1.0 : 2.0) * 2.5e-3;
    CHECK(r.support_indices.size() == core::default_support_count(m));
    for (const auto i : r.support_indices) {
      const auto& obs = *r.shots[i].observation;
      const Eigen::Vector3d p = geometry::xyz_from_polar({obs.hz_rad, obs.v_rad, obs.distance_m}) - w.ip();
      const double u = p.dot(w.u_axis());
      const double v = p.dot(w.v_axis());
      CHECK(u >= clearance * 0.99);
      CHECK(v >= clearance * 0.99);
      CHECK(std::hypot(u, v) <= radius * 1.02);
    }
  }
}

TEST_CASE("a creased face is refused by the plain plane and measured by the robust one") {
  // The face curves away beyond 0.1 m from the vertical edge (32 mm at 0.5 m): a
  // plain plane over the 0.5 m ROI is not planar; the 75 mm neighbourhood is.
  World w;
  w.sigma_d_m = 0.5e-3;
  w.depth = [](double u, double) { return u > 0.1 ? 0.2 * (u - 0.1) * (u - 0.1) : 0.0; };
  auto plain = corner_test::run(corner_test::options_for(CornerMethod::support_plane, w), w);
  REQUIRE(std::holds_alternative<core::CornerFailure>(plain));
  const auto& refusal = std::get<core::CornerFailure>(plain);
  CHECK(refusal.code == "surface_not_planar");
  CHECK(refusal.data["failed"][0] == "sigma0_ratio");
  REQUIRE(refusal.withheld != nullptr);
  CHECK(refusal.withheld->residuals_m.size() == core::kDefaultPlaneSupports);

  auto robust = corner_test::run(corner_test::options_for(CornerMethod::robust_plane, w), w);
  CHECK(error_of(robust, w) < 2e-3);
  CHECK(error_of(robust, w) < 4 * result_of(robust).sigma_m);
}

TEST_CASE("robust line finds the straight part beyond a fillet that fools the plain line") {
  // A 30 mm fillet along the top edge (thesis Table 5.3): the plain line at
  // 2.5 mm from the edge lies on the curve, about 13 mm behind the corner.
  World w;
  const double r = 0.03;
  w.depth = top_edge_fillet(r);
  // The plain line lies behind the face its probes saw next to the corner:
  // refused (corner_integrity.hpp, corner_behind_face, and the probes lie in
  // front of the line: probes_not_in_front), its estimate withheld.
  const auto plain = corner_test::run(corner_test::options_for(CornerMethod::support_line, w), w);
  REQUIRE(std::holds_alternative<core::CornerFailure>(plain));
  const auto& refusal = std::get<core::CornerFailure>(plain);
  CHECK(refusal.code == "face_mismatch");
  CHECK(refusal.data["failed"] == nlohmann::json::array({"corner_behind_face", "probes_not_in_front"}));
  REQUIRE(refusal.withheld != nullptr);
  CHECK((refusal.withheld->point - w.ip()).norm() > 5e-3);
  const double robust = error_of(corner_test::run(corner_test::options_for(CornerMethod::robust_line, w), w), w);
  CHECK(robust < 1e-3);
}

TEST_CASE("robust line keeps one profile step clear of where a rounded edge stops looking curved") {
  // A 30 mm fillet along the top edge, read without noise but judged against
  // n2's 0.75 mm: the walk's limit is 3.29 sigma, 2.5 mm. The profile shots
  // lie 5, 15, 25, 35 ... mm from the edge; 15 mm (4 mm deep) is off the
  // line, 25 mm (0.42 mm deep) passes the walk although it is on the curve.
  // A line there would run 0.42 mm behind the face; one step further out it
  // is on the flat part.
  World w;
  const double r = 0.03;
  w.depth = top_edge_fillet(r);
  auto o = corner_test::options_for(CornerMethod::robust_line, w);
  o.sensor.distance_ua_m = 0.75e-3;
  const auto res = result_of(corner_test::run(o, w));
  REQUIRE_FALSE(res.support_indices.empty());
  for (const auto i : res.support_indices) {
    const auto& obs = *res.shots[i].observation;
    const Eigen::Vector3d p = geometry::xyz_from_polar({obs.hz_rad, obs.v_rad, obs.distance_m}) - w.ip();
    INFO("support shot " << i << " at " << p.dot(w.v_axis()) << " m from the edge");
    CHECK(p.dot(w.v_axis()) >= r);
  }
  CHECK((res.point - w.ip()).norm() < 0.05e-3);
}

TEST_CASE("robust line states the probes behind its line when its profile shows a sharp edge") {
  // A sharp-edged face with a 3 mm dip where the probes lie (12-50 mm from
  // both edges), read without noise, judged against 0.75 mm. The profile is
  // straight up to its first shot, so nothing says the edge is rounded: the
  // probes 3 mm behind the line are relief the line does not see between
  // itself and the corner, and the stated sigma carries it.
  World w;
  w.depth = [](double u, double v) {
    const bool dip = u >= 0.012 && u <= 0.05 && v >= 0.012 && v <= 0.05;
    return dip ? 3e-3 : 0.0;
  };
  auto o = corner_test::options_for(CornerMethod::robust_line, w);
  o.sensor.distance_ua_m = 0.75e-3;
  const auto res = result_of(corner_test::run(o, w));
  INFO("sigma " << res.sigma_m << " m");
  CHECK(res.sigma_m > 2.5e-3);
}

TEST_CASE("robust plane keeps the shallow start of a rounded edge out of its plane (0.25 pi, 30 mm fillet, n2)") {
  // Thesis Table 5.3's fillet target seen at 0.25 pi with n2 noise: both edges
  // at the corner are rounded with r = 30 mm (a sphere octant at the corner
  // itself, as sim_hal's corner_target). The first ~11 mm of the curve lie
  // within RANSAC's 3 sigma band; taken in, they tilt the plane and the
  // corner was 6 mm off on average (docs/results.md before this test).
  World w;
  w.incidence_rad = std::numbers::pi / 4;
  w.sigma_d_m = 0.75e-3;
  const double r = 0.03;
  w.depth = [r](double u, double v) {
    const double q = std::min(std::hypot(std::max(r - u, 0.0), std::max(r - v, 0.0)), r);
    return r -
           std::sqrt(std::max(r * r - q * q, 0.0));  // q = r: with an FMA (aarch64) r·r − q·q can come out just below 0
  };
  const int tests = 40;
  double sum = 0.0, depth_sum = 0.0;
  int results = 0, kept = 0;
  for (int k = 1; k <= tests; ++k) {
    w.rng.seed(static_cast<std::uint64_t>(k));
    auto o = corner_test::options_for(CornerMethod::robust_plane, w);
    o.seed = static_cast<std::uint64_t>(k);
    const auto step = corner_test::run(o, w);
    if (const auto* failure = std::get_if<core::CornerFailure>(&step)) {
      MESSAGE("test " << k << ": " << failure->code << ": " << failure->message);
      continue;
    }
    if (!std::holds_alternative<core::CornerResult>(step)) continue;
    ++results;
    const auto& res = std::get<core::CornerResult>(step);
    sum += (res.point - w.ip()).norm();
    for (const auto i : res.support_indices) {
      const auto& obs = *res.shots[i].observation;
      const Eigen::Vector3d p = geometry::xyz_from_polar({obs.hz_rad, obs.v_rad, obs.distance_m}) - w.ip();
      depth_sum += w.depth(p.dot(w.u_axis()), p.dot(w.v_axis()));
      ++kept;
    }
  }
  CHECK(results == tests);
  const double mean = sum / std::max(results, 1);
  const double mean_depth = depth_sum / std::max(kept, 1);
  INFO("mean error " << mean << " m over " << results << " results; kept points " << mean_depth
                     << " m deep on average");
  MESSAGE("mean error " << mean << " m; kept points " << mean_depth << " m deep on average");
  CHECK(mean < 1e-3);
  // The points the plane rests on are on the flat part: on average a small
  // fraction of sigma deep (the curve's first 11 mm average 0.7 mm).
  CHECK(mean_depth < 0.1e-3);
}

TEST_CASE("user support directions skip the probes") {
  World w;
  auto o = corner_test::options_for(CornerMethod::support_plane, w);
  o.face.reset();
  o.support = {{-0.01, 1.5808}, {-0.02, 1.5808}, {-0.01, 1.5908}, {-0.03, 1.6}};
  const auto r = result_of(corner_test::run(o, w));
  CHECK(r.shots.size() == 4);
  CHECK((r.point - w.ip()).norm() < 1e-8);
  CHECK(r.residuals_m.size() == 4);
}

TEST_CASE("bad options and missing targets give specific failures") {
  World w;
  auto o = corner_test::options_for(CornerMethod::support_plane, w);
  o.face.reset();
  auto created = core::CornerProcedure::create(o);
  REQUIRE(std::holds_alternative<core::CornerFailure>(created));
  CHECK(std::get<core::CornerFailure>(created).code == "invalid_options");
  CHECK(std::get<core::CornerFailure>(created).data["field"] == "face");

  // The direct method needs the face its probes check.
  auto faceless = corner_test::options_for(CornerMethod::direct, w);
  faceless.face.reset();
  auto no_face = core::CornerProcedure::create(faceless);
  REQUIRE(std::holds_alternative<core::CornerFailure>(no_face));
  CHECK(std::get<core::CornerFailure>(no_face).data["field"] == "face");

  auto zenith = corner_test::options_for(CornerMethod::direct, w);
  zenith.target.v_rad = 0.0;
  auto z = core::CornerProcedure::create(zenith);
  REQUIRE(std::holds_alternative<core::CornerFailure>(z));
  CHECK(std::get<core::CornerFailure>(z).data["field"] == "target");

  auto few = corner_test::options_for(CornerMethod::support_line, w);
  few.support = {{0.0, 1.6}};
  REQUIRE(std::holds_alternative<core::CornerFailure>(core::CornerProcedure::create(few)));

  // The face is on the other side: the first probe misses.
  auto wrong = corner_test::options_for(CornerMethod::support_plane, w);
  wrong.face = core::CornerFace{+1, -1};
  auto miss = corner_test::run(wrong, w);
  REQUIRE(std::holds_alternative<core::CornerFailure>(miss));
  CHECK(std::get<core::CornerFailure>(miss).code == "no_target");
}

TEST_CASE("the stated uncertainty covers the error on a noisy planar face") {
  World w;
  w.incidence_rad = std::numbers::pi / 4;
  w.sigma_d_m = 0.75e-3;
  // support_point: its error is eqn. 5.2's 1.25 mm range difference plus
  // noise; with that difference in the budget (RSS, b bᵀ) a 2 sigma radius
  // covers P(|1.25 + N(0, 0.75)| mm ≤ 2.92 mm) ≈ 0.987 of the tests.
  for (auto m : {CornerMethod::support_point, CornerMethod::support_line, CornerMethod::support_plane,
                 CornerMethod::robust_plane}) {
    int covered = 0;
    const int tests = 200;
    // Each method its own noise stream, so that one method's shot count does
    // not change the readings of the next.
    const World each = w;
    for (int k = 0; k < tests; ++k) {
      auto o = corner_test::options_for(m, each);
      o.seed = static_cast<std::uint64_t>(k + 1);
      const auto r = result_of(corner_test::run(o, each));
      if ((r.point - w.ip()).norm() <= 2 * r.sigma_m) ++covered;
    }
    INFO(core::to_string(m) << " covered " << covered << " of " << tests);
    CHECK(covered >= 0.88 * tests);
    CHECK(covered <= 0.995 * tests);
  }
}

TEST_CASE("a direct shot split with a wall behind the corner is refused as mixed_target, with advice") {
  World w;
  w.backdrop_behind_m = 0.5;
  // Aimed just outside the plate: the beam (a single ray in this world) hits
  // the wall, as the lab board's corner does (docs/scenes.md).
  auto o = corner_test::options_for(CornerMethod::direct, w);
  o.target = core::offset_direction(o.target, *o.face, -1e-5, -1e-5);
  const auto step = corner_test::run(o, w);
  REQUIRE(std::holds_alternative<core::CornerFailure>(step));
  const auto& f = std::get<core::CornerFailure>(step);
  CHECK(f.code == "mixed_target");
  CHECK(f.data["failed"] == nlohmann::json::array({"depth_step_target"}));
  CHECK(f.data["integrity"]["verdict"] == "failed");
  CHECK(f.data["advice"].get<std::string>().find("support_plane") != std::string::npos);
  REQUIRE(f.withheld != nullptr);
  CHECK((f.withheld->point - w.ip()).norm() > 0.4);
  // Inside the face the same scene passes.
  const auto good = result_of(corner_test::run(corner_test::options_for(CornerMethod::direct, w), w));
  CHECK(good.integrity.good());
  CHECK((good.point - w.ip()).norm() < 1e-8);
}

TEST_CASE("the wrong face in front of a wall is refused as face_mismatch by every method") {
  World w;
  w.backdrop_behind_m = 0.5;
  w.sigma_d_m = 0.75e-3;
  for (const auto m : core::all_corner_methods()) {
    INFO(core::to_string(m));
    auto o = corner_test::options_for(m, w);
    o.face = core::CornerFace{+1, -1};  // upper_right: the wall beyond the corner
    const auto step = corner_test::run(o, w);
    REQUIRE(std::holds_alternative<core::CornerFailure>(step));
    const auto& f = std::get<core::CornerFailure>(step);
    CHECK(f.code == "face_mismatch");
    CHECK(f.data["failed"].size() >= 1);
    CHECK(f.data["failed"][0].get<std::string>().starts_with("edge_"));
    // The right face passes its edge checks: across them lies the wall.
    const auto right = corner_test::run(corner_test::options_for(m, w), w);
    if (const auto* r = std::get_if<core::CornerResult>(&right)) {
      CHECK(r->integrity.find("edge_h")->passed());
      CHECK(r->integrity.find("edge_v")->passed());
    }
  }
}

TEST_CASE("a plain fit states the relief its probes see next to the corner") {
  // A 5 mm deep dent right next to the corner, where the probes land (20–40
  // mm from both edges) and which the support line (2.5 mm from the
  // horizontal edge) and its residuals never see: the line's corner is an
  // extrapolation the probes contradict, so its sigma states their offset
  // (corner_integrity.hpp, probe_offset_shift, significant_either).
  World w;
  w.depth = [](double u, double v) { return u > 0.012 && u < 0.06 && v > 0.012 && v < 0.06 ? 5e-3 : 0.0; };
  const auto line = result_of(corner_test::run(corner_test::options_for(CornerMethod::support_line, w), w));
  CHECK(line.sigma_m > 4e-3);
  CHECK(line.sigma_m < 6e-3);
  // Without the dent the probes agree and the sigma stays the noise-free floor's.
  World flat;
  const auto plain = result_of(corner_test::run(corner_test::options_for(CornerMethod::support_line, flat), flat));
  CHECK(plain.sigma_m < 1e-3);
}

TEST_CASE("support_plane states the shift a rounded edge leaves in its plane") {
  // Both edges rounded with r = 30 mm (sim_hal's fillet target), noise-free,
  // the planarity test off so that the plane keeps its points on the curve:
  // they pull the plane behind the flat part, and rounded_edge_shift states
  // that (corner_integrity.hpp), so that 2 sigma covers the error in every
  // seed (without the term seed 6's 3.1 mm error lies beyond its 2 sigma of
  // 2.5 mm).
  World w;
  const double r = 0.03;
  w.depth = [r](double u, double v) {
    const double q = std::min(std::hypot(std::max(r - u, 0.0), std::max(r - v, 0.0)), r);
    return r -
           std::sqrt(std::max(r * r - q * q, 0.0));  // q = r: with an FMA (aarch64) r·r − q·q can come out just below 0
  };
  auto o = corner_test::options_for(CornerMethod::support_plane, w);
  o.planarity_check = false;
  int results = 0;
  for (int k = 1; k <= 20; ++k) {
    o.seed = static_cast<std::uint64_t>(k);
    const auto step = corner_test::run(o, w);
    const core::CornerResult* res = std::get_if<core::CornerResult>(&step);
    if (const auto* f = std::get_if<core::CornerFailure>(&step)) res = f->withheld.get();
    if (res == nullptr) continue;
    ++results;
    const double error = (res->point - w.ip()).norm();
    INFO("seed " << k << " error " << error << " sigma " << res->sigma_m);
    CHECK(error <= 2 * res->sigma_m);
  }
  CHECK(results == 20);
}
