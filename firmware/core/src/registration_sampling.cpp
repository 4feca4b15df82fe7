// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <set>

#include "tachy/core/tsp.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

std::string check(const SamplingOptions& o) {
  if (o.samples < 6 || o.samples > kMaxRefineSamples) {
    return fmt::format("samples must be in [6, {}] (6 determine a 6-DoF pose), got {}", kMaxRefineSamples, o.samples);
  }
  if (!(o.edge_margin_m >= 0.0) || !std::isfinite(o.edge_margin_m)) return "edge_margin_m must be finite and >= 0";
  if (!(o.candidate_spacing_m > 0.0) || !std::isfinite(o.candidate_spacing_m)) return "candidate_spacing_m must be > 0";
  if (o.max_candidates_per_polygon < 1 || o.max_candidates_per_polygon > 100000) {
    return "max_candidates_per_polygon must be in [1, 100000]";
  }
  if (!(o.max_incidence_rad > 0.0 && o.max_incidence_rad <= std::numbers::pi / 2)) {
    return "max_incidence_rad must be in (0, pi/2]";
  }
  if (!(o.min_range_m >= 0.0 && o.min_range_m < o.max_range_m) || !std::isfinite(o.max_range_m)) {
    return "the range must satisfy 0 <= min_range_m < max_range_m < inf";
  }
  if (o.visibility_rays < 100 || o.visibility_rays > 1'000'000) return "visibility_rays must be in [100, 1000000]";
  return {};
}

/// Direction k of n on a Fibonacci lattice over the sphere.
Vector3d fibonacci_direction(std::size_t k, std::size_t n) {
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  const double z = 1.0 - 2.0 * (static_cast<double>(k) + 0.5) / static_cast<double>(n);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  const double phi = golden * static_cast<double>(k);
  return {r * std::cos(phi), r * std::sin(phi), z};
}

/// One polygon's remaining candidates and, for SamplePick::kSpread, each
/// one's squared distance to the nearest sample picked so far. Two things
/// keep the farthest-point choice cheap (it was the planner's largest own
/// cost: every candidate against every pick, on every visit): the distances
/// are brought up to date lazily, folding in only the picks made since the
/// polygon's last visit, and the candidates' coordinates sit in three
/// contiguous arrays, so the fold runs two candidates per instruction.
struct CandidateList {
  std::vector<SampleTarget> targets;
  std::vector<double> x, y, z;           ///< targets[c].p_cad, by coordinate
  std::vector<double> nearest_pick_m2;   ///< parallel to targets
  std::size_t picks_folded = 0;          ///< picks already in nearest_pick_m2

  explicit CandidateList(std::vector<SampleTarget> list) : targets(std::move(list)) {
    for (const auto& t : targets) {
      x.push_back(t.p_cad.x());
      y.push_back(t.p_cad.y());
      z.push_back(t.p_cad.z());
    }
    nearest_pick_m2.assign(targets.size(), std::numeric_limits<double>::infinity());
  }

  void fold_in(const std::vector<SampleTarget>& picked) {
    const std::size_t n = targets.size();
    for (; picks_folded < picked.size(); ++picks_folded) {
      const Vector3d& q = picked[picks_folded].p_cad;
      for (std::size_t c = 0; c < n; ++c) {
        const double dx = x[c] - q.x(), dy = y[c] - q.y(), dz = z[c] - q.z();
        const double d2 = dx * dx + dy * dy + dz * dz;
        nearest_pick_m2[c] = d2 < nearest_pick_m2[c] ? d2 : nearest_pick_m2[c];
      }
    }
  }

  /// The candidate farthest from every pick (the first of equals).
  std::size_t farthest(const std::vector<SampleTarget>& picked) {
    fold_in(picked);
    std::size_t best = 0;
    for (std::size_t c = 1; c < targets.size(); ++c) {
      if (nearest_pick_m2[c] > nearest_pick_m2[best]) best = c;
    }
    return best;
  }

  SampleTarget take(std::size_t i) {
    SampleTarget t = targets[i];
    const auto swap_remove = [i](auto& v) {
      v[i] = v.back();
      v.pop_back();
    };
    swap_remove(targets);
    swap_remove(x);
    swap_remove(y);
    swap_remove(z);
    swap_remove(nearest_pick_m2);
    return t;
  }
};

/// Alg. 3 of the thesis: visit the polygons in turn, one sample from each,
/// until `samples` are picked or the candidates run out. Removes the picks
/// from `candidates` (what is left becomes the spares).
std::vector<SampleTarget> pick_round_robin(std::vector<std::vector<SampleTarget>>& candidates,
                                           const SamplingOptions& o, std::mt19937_64& rng) {
  std::vector<CandidateList> lists;
  lists.reserve(candidates.size());
  for (auto& targets : candidates) lists.emplace_back(std::move(targets));
  std::vector<SampleTarget> picked;
  while (picked.size() < o.samples && !lists.empty()) {
    for (std::size_t k = 0; k < lists.size() && picked.size() < o.samples;) {
      auto& list = lists[k];
      std::uniform_int_distribution<std::size_t> pick(0, list.targets.size() - 1);
      std::size_t i = pick(rng);
      const bool polygon_has_pick = std::any_of(
          picked.begin(), picked.end(), [&](const SampleTarget& t) { return t.polygon == list.targets[i].polygon; });
      if (o.pick == SamplePick::kSpread && polygon_has_pick) i = list.farthest(picked);
      picked.push_back(list.take(i));
      if (list.targets.empty()) {
        lists.erase(lists.begin() + static_cast<std::ptrdiff_t>(k));
      } else {
        ++k;
      }
    }
  }
  candidates.clear();
  for (auto& list : lists) candidates.push_back(std::move(list.targets));
  return picked;
}

}  // namespace

Direction direction_to(const Eigen::Isometry3d& T_cad_instrument, const Vector3d& p_cad) {
  const auto polar = geometry::polar_from_xyz(T_cad_instrument.inverse() * p_cad);
  return Direction{polar.hz_rad, polar.v_rad};
}

RegistrationResult<SamplePlan> plan_refinement_samples(const CadModel& cad, const Eigen::Isometry3d& T_cad_instrument,
                                                       const Direction& start, const hal::ServoModel& servo,
                                                       const SamplingOptions& o) {
  if (const auto problem = check(o); !problem.empty()) return RegistrationError{"invalid_params", problem};
  const Vector3d station = T_cad_instrument.translation();
  if (!station.allFinite() || !T_cad_instrument.linear().allFinite()) {
    return RegistrationError{"invalid_params", "the coarse pose is not finite"};
  }
  const auto& polys = cad.polygons().polygons;

  // 1. Potentially visible set.
  std::set<std::uint32_t> visible;
  for (std::size_t k = 0; k < o.visibility_rays; ++k) {
    const auto ray = geometry::make_ray(station, fibonacci_direction(k, o.visibility_rays), 0.0, o.max_range_m);
    const auto [poly, t] = cad.first_polygon_hit(ray);
    if (poly != geometry::kNoPolygon && t >= o.min_range_m) visible.insert(poly);
  }

  // 2. Candidates per visible polygon.
  SamplePlan plan;
  plan.visible_polygons.assign(visible.begin(), visible.end());
  const double cos_max = std::cos(o.max_incidence_rad);
  std::vector<std::vector<SampleTarget>> candidates;
  for (const auto id : plan.visible_polygons) {
    const auto& poly = polys[id];
    const Vector2d extent = poly.max_2d - poly.min_2d;
    double spacing = o.candidate_spacing_m;
    const double cap = static_cast<double>(o.max_candidates_per_polygon);
    if ((extent.x() / spacing + 1.0) * (extent.y() / spacing + 1.0) > cap) {
      spacing = std::sqrt(std::max(extent.x() * extent.y(), 1e-12) / cap);
      while ((extent.x() / spacing + 1.0) * (extent.y() / spacing + 1.0) > cap) spacing *= 1.1;
    }
    std::vector<SampleTarget> list;
    // An even number of steps per axis puts grid lines through the middle of
    // the bounding rectangle, so narrow faces (a pillar's) keep candidates.
    const auto steps = [&](double length) {
      return std::max<long>(2, 2 * static_cast<long>(std::ceil(length / (2.0 * spacing))));
    };
    const long nu = steps(extent.x()), nv = steps(extent.y());
    const Vector2d step(extent.x() / static_cast<double>(nu), extent.y() / static_cast<double>(nv));
    for (long i = 0; i <= nu; ++i) {
      for (long j = 0; j <= nv; ++j) {
        const Vector2d uv = poly.min_2d + Vector2d(static_cast<double>(i) * step.x(), static_cast<double>(j) * step.y());
        const Vector3d p = poly.from_2d(uv);
        if (!poly.contains_projection(p) || poly.distance_to_outline_m(p) < o.edge_margin_m) continue;
        const Vector3d to = p - station;
        const double range = to.norm();
        if (range < o.min_range_m || range > o.max_range_m) continue;
        const Vector3d dir = to / range;
        const double cos_inc = std::abs(dir.dot(poly.plane.normal));
        if (cos_inc < cos_max) continue;
        const auto ray = geometry::make_ray(station, dir, 0.0, range + 0.01);
        const auto [hit_poly, t] = cad.first_polygon_hit(ray);
        if (hit_poly != id || std::abs(t - range) > 1e-3) continue;  // occluded
        SampleTarget s;
        s.polygon = id;
        s.p_cad = p;
        s.direction = direction_to(T_cad_instrument, p);
        s.expected_distance_m = range;
        s.incidence_rad = std::acos(std::min(1.0, cos_inc));
        list.push_back(s);
      }
    }
    plan.candidate_count += list.size();
    if (!list.empty()) candidates.push_back(std::move(list));
  }
  if (candidates.empty()) {
    return RegistrationError{"no_visible_surfaces",
                             fmt::format("no sample candidate survived the filters ({} potentially visible polygons, "
                                         "edge margin {:.3f} m)",
                                         plan.visible_polygons.size(), o.edge_margin_m),
                             {{"visible_polygons", plan.visible_polygons.size()}}};
  }

  // 3. Alg. 3: greedy round robin over the polygons.
  std::mt19937_64 rng(o.seed);
  const std::vector<SampleTarget> picked = pick_round_robin(candidates, o, rng);
  for (auto& list : candidates) {
    std::shuffle(list.begin(), list.end(), rng);
    plan.spares.insert(plan.spares.end(), list.begin(), list.end());
  }

  // 4. Measurement order.
  std::vector<Direction> dirs;
  for (const auto& s : picked) dirs.push_back(s.direction);
  if (dirs.size() == 1) {
    plan.targets = picked;
  } else {
    const auto costs = pointing_cost_matrix(start, dirs, servo, PointingMetric::kSlewTime);
    const auto tsp = solve_tsp(costs);
    for (const auto i : tsp.order) plan.targets.push_back(picked[i]);
    plan.planned_slew_s = tsp.cost;
    plan.given_order_slew_s = tsp.given_order_cost;
  }
  return plan;
}

}  // namespace tachy::core
