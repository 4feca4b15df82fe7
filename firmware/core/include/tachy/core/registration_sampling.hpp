// SPDX-License-Identifier: Apache-2.0
// Robust sampling for the pose refinement (thesis §6.1.5) and its
// measurement order (§6.1.6):
//   1. potentially visible set: rays from the coarse station position in
//      SamplingOptions::visibility_rays directions evenly spread over the
//      sphere (a Fibonacci lattice); every polygon one of them hits first is
//      potentially visible;
//   2. candidates: a regular grid on each visible polygon (spacing
//      candidate_spacing_m, coarser for polygons that would exceed
//      max_candidates_per_polygon), kept when
//        - at least edge_margin_m from the polygon's outline — joints,
//          skirting, rounded edges and mixed-pixel returns live there
//          (§6.1.5, Juretzko; with the default 0.15 m a 30 mm rounding plus a
//          few centimetres of coarse-pose error are cleared),
//        - first hit of the ray from the coarse station (not occluded),
//        - seen at an incidence below max_incidence_rad (grazing shots
//          stretch the footprint and the error of a small pose error),
//        - inside the EDM's range;
//   3. greedy picking (Alg. 3): round robin over the polygons, one candidate
//      of each per round, until `samples` are picked or no candidates remain.
//      Which candidate: SamplePick::kRandom is Alg. 3's RANDOM_SAMPLE
//      (std::mt19937_64 seeded from the options); SamplePick::kSpread (the
//      default) takes a random first candidate per polygon and then the one
//      farthest from every sample picked so far — the "well distributed"
//      samples §6.1.5 asks for, with longer lever arms for the rotation
//      (measured: e_r after ICP drops by about a third, docs/results.md);
//   4. the picked directions ordered as an open-path TSP from the current
//      pointing by slew time (core/tsp.hpp; eqns. 6.8–6.10).
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

#include "tachy/core/pointing_cost.hpp"
#include "tachy/core/registration_cad.hpp"
#include "tachy/hal/axis_motion.hpp"

namespace tachy::core {

/// Most samples one refinement measures (bounds the job and the ICP).
inline constexpr std::size_t kMaxRefineSamples = 500;

enum class SamplePick { kRandom, kSpread };

struct SamplingOptions {
  SamplePick pick = SamplePick::kSpread;
  std::size_t samples = 30;                 ///< Alg. 3's sample_cnt, 6 … kMaxRefineSamples
  double edge_margin_m = 0.15;              ///< ≥ 0
  double candidate_spacing_m = 0.10;        ///< > 0
  std::size_t max_candidates_per_polygon = 400;
  double max_incidence_rad = 1.3089969389957472;  ///< 75°
  double min_range_m = 0.5;
  double max_range_m = 200.0;
  std::size_t visibility_rays = 4000;       ///< potentially-visible-set rays, ≥ 100
  std::uint64_t seed = 0x7265'6669'6e65'0001ULL;
};

struct SampleTarget {
  std::uint32_t polygon = 0;
  Eigen::Vector3d p_cad = Eigen::Vector3d::Zero();
  Direction direction;               ///< instrument Hz, V under the coarse pose
  double expected_distance_m = 0.0;  ///< from the coarse pose
  double incidence_rad = 0.0;
};

struct SamplePlan {
  std::vector<SampleTarget> targets;  ///< in measurement (TSP) order
  std::vector<std::uint32_t> visible_polygons;
  std::size_t candidate_count = 0;    ///< candidates that passed every filter
  /// Unpicked candidates, per polygon, for replacing a sample that returned
  /// no target (same polygon first).
  std::vector<SampleTarget> spares;
  double planned_slew_s = 0.0;        ///< TSP cost of `targets` from the start
  double given_order_slew_s = 0.0;    ///< the same in picking order, for comparison
};

/// Errors: invalid_params (options out of range), no_visible_surfaces (no
/// candidate survived the filters; data says how many polygons were seen).
RegistrationResult<SamplePlan> plan_refinement_samples(const CadModel& cad, const Eigen::Isometry3d& T_cad_instrument,
                                                       const Direction& start, const hal::ServoModel& servo,
                                                       const SamplingOptions& options = {});

/// Instrument direction of a CAD point under a pose.
Direction direction_to(const Eigen::Isometry3d& T_cad_instrument, const Eigen::Vector3d& p_cad);

}  // namespace tachy::core
