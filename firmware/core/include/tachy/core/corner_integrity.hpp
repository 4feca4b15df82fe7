// SPDX-License-Identifier: Apache-2.0
// The integrity checks of an assisted corner (thesis ch. 5): whether the
// readings can support the corner they give, and the terms the stated
// covariance needs so that it covers the error where they can. Every check is
// a statistical test at the options' false-alarm rate α (integrity.hpp,
// kIntegrityFalseAlarmRate) against the instrument's a-priori σ:
//
//  - depth_step_<role> (mixed_target): the direct or nearby shot must lie on
//    the plane of the three probe shots just inside the face. A beam split
//    between the face and a surface behind it (thesis fig. 5.1), or a shot
//    where a rounded edge leaves the face, reads another range. Two-sided.
//  - edge_h, edge_v (face_mismatch): one shot just across each of the
//    corner's two edges, outside the face, must NOT lie on the face's plane:
//    a face that continues across an edge has no corner there (the wall seen
//    past a board's corner, the wrong --face). No return passes (the face
//    ends). Two-sided.
//  - sigma0_ratio (surface_not_planar): the variance factor test of the line
//    or plane fit, r·σ₀²/σ² ~ χ²(r).
//  - corner_behind_face (face_mismatch): the fitted corner must not lie
//    behind the probes' face along the view ray. A rounded or worn edge only
//    removes material (corner_flat_part.hpp), so a corner extrapolated from
//    the flat part may lie in front of the probes, never behind them; a line
//    along a rounded edge, or support on another surface, lies behind.
//    One-sided.
//  - profile_agreement (surface_not_planar): robust_line's line along the
//    edge and its profile across it must give the same corner. Two-sided.
//  - probes_not_in_front (face_mismatch): every probe's range against the
//    fitted line or plane along the probe's own ray; like corner_behind_face
//    a model may lie in front of the probes (material removed), not behind
//    them, but nothing is extrapolated to the corner. One-sided, alpha shared
//    among the probes.
//
// Covariance terms for a fit (JCGM 100:2008): the a-posteriori variance
// factor σ₀²/σ² scales the propagated covariance when it exceeds 1, and the
// residual variance beyond the noise (the surface's relief about the fitted
// plane or line, which does not average down at the corner) enters as a
// Type B term along the view ray; for robust_line so does the face's tilt
// across the edge that its profile sees (cross_slope_shift), for every line
// and plane method the shift a rounded edge leaves in the fit
// (rounded_edge_shift), and what the probes next to the corner see of the
// model there (probe_offset, probe_offset_shift).
//
// Frames and units as corner_method.hpp: instrument frame, metres, radians.
#pragma once

#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string_view>

#include "tachy/core/corner_estimate.hpp"
#include "tachy/core/corner_method.hpp"
#include "tachy/core/integrity.hpp"

namespace tachy::core {

/// Standard uncertainties below this are the simulator's and rounding's
/// precision, not the instrument's: noise-free readings are judged against it.
inline constexpr double kCornerPrecisionFloorM = 3e-5;

/// The two-sided normal limit |z| of a test at false-alarm rate alpha
/// (sqrt of the χ²(1) quantile; 3.29 at 1e-3).
double normal_two_sided_limit(double alpha);
/// The one-sided normal limit z at false-alarm rate alpha (3.09 at 1e-3).
double normal_one_sided_limit(double alpha);

/// Where a direction meets the plane through the three probe shots: the
/// range and its standard uncertainty from the probes' sensor terms.
struct FaceRange {
  double range_m = 0.0;
  double sigma_m = 0.0;
};
std::optional<FaceRange> face_range(const Direction& direction, std::span<const CornerObservation> probes,
                                    const SensorUncertainty& sensor);

/// depth_step_<role>: |d_shot − d_face| ≤ z·sqrt(σ_d² + σ_face²). Returns
/// whether it passed (a face that cannot be evaluated fails).
bool check_shot_on_face(Integrity& integrity, std::string_view role, const CornerObservation& shot,
                        std::span<const CornerObservation> probes, const SensorUncertainty& sensor, double alpha);

/// edge_h (across the horizontal edge) and edge_v (across the vertical
/// edge): |d_edge − d_face| ≥ z·σ, or no return at all (value +∞, shown as
/// null in JSON).
void check_face_edges(Integrity& integrity, const std::array<std::optional<CornerObservation>, 2>& across,
                      std::span<const CornerObservation> probes, const SensorUncertainty& sensor, double alpha);

/// The residuals of a line or plane fit against the a-priori σ of each
/// reading projected on the residual's direction (plane: the normal; line:
/// perpendicular to it, EDM noise dominant).
struct FitQuality {
  double redundancy = 0.0;          ///< plane N − 3; line N − 2 (the noise spans one direction per point)
  double weighted_sum = 0.0;        ///< Σ rᵢ²/σᵢ² ~ χ²(redundancy) when the model holds
  double variance_factor = 1.0;     ///< σ₀²/σ² = weighted_sum / redundancy
  double relief_variance_m2 = 0.0;  ///< residual variance beyond the noise, along the residual direction
  double range_per_offset = 1.0;    ///< metres of corner range per metre of surface offset at the target
};
/// nullopt for point models, too few readings or a degenerate fit.
std::optional<FitQuality> fit_quality(CornerModel model, const Direction& target,
                                      std::span<const CornerObservation> readings, const SensorUncertainty& sensor);

/// sigma0_ratio: σ₀/σ ≤ sigma0_ratio_limit(alpha, r).
bool check_fit(Integrity& integrity, const FitQuality& quality, double alpha);

/// C ← max(1, σ₀²/σ²)·C + (relief · range_per_offset)² r̂ r̂ᵀ.
void apply_fit_quality(CornerEstimate& estimate, const FitQuality& quality, const Direction& target);

/// corner_behind_face: (t_fit − t_face) ≤ z₁·sqrt(σ_fit² + σ_face²) along
/// the view ray, σ_fit from the estimate's covariance.
bool check_corner_not_behind_face(Integrity& integrity, const Direction& target, const CornerEstimate& estimate,
                                  std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                                  double alpha);

/// probes_not_in_front (face_mismatch): each probe shot's range against the
/// fitted line or plane along the probe's own ray (plane: the ray–plane
/// intersection; line: the ray's closest approach to the line, as for the
/// corner). A rounded or worn edge only removes material, so the probes next
/// to the corner may lie behind the model's surface, never in front of it; a
/// model fitted behind the face (a support line along a rounded edge, support
/// on another surface) fails. Value: the largest standardized excess
/// (t_model − d_probe)/sqrt(σ_model² + σ_d²) of the three; limit: the
/// one-sided normal limit at alpha/3 (Bonferroni over the probes). Unlike
/// corner_behind_face it does not extrapolate the probes' plane to the corner,
/// so its σ is the single shot's, not 3× that.
bool check_probes_not_in_front(Integrity& integrity, CornerModel model, std::span<const CornerObservation> readings,
                               std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                               double alpha);

/// profile_agreement (surface_not_planar): robust_line's line along the edge
/// and the straight part of its profile across the edge, both extrapolated to
/// the edge point where the profile crosses it (`crossing`: that point's
/// direction; the estimates lie on its ray), must agree along that ray:
/// |t_line − t_profile| ≤ z·sqrt(σ_line² + σ_profile²). On one plane the two
/// lines meet there; if they do not, the face next to the corner is not one
/// plane (facets, a rounded vertical edge under the profile).
bool check_profile_agreement(Integrity& integrity, const Direction& crossing, const CornerEstimate& line,
                             const CornerEstimate& profile, double alpha);

/// robust_line's cross-slope term: the line model (eqns. 5.3–5.7) takes the
/// corner at the view ray's closest approach to the line, i.e. it takes the
/// face between the line and the edge to contain the direction perpendicular
/// to both the ray and the line. A face that tilts across the edge (an uneven
/// face, a view that is oblique across the edge) moves the corner by that tilt
/// times the line's distance from the edge. The profile's straight part
/// measures the tilt: the corner on the plane through the line spanned by the
/// line's and the profile's directions, minus `line_corner`, is that shift
/// (instrument frame, metres). nullopt when either fit or the intersection is
/// degenerate.
std::optional<Eigen::Vector3d> cross_slope_shift(const Direction& target, std::span<const CornerObservation> line,
                                                 std::span<const CornerObservation> profile,
                                                 const Eigen::Vector3d& line_corner);

/// The line and plane methods' rounded-edge term. A rounded edge leaves
/// the face gradually, its first millimetres within the noise of single
/// shots, so those points survive RANSAC and the flat part's walk and pull
/// the fit behind the flat part, more so extrapolated to the corner. The
/// support's depth (plane: along its normal; line: along the view ray,
/// perpendicular to the line) is fitted by weighted least squares as the
/// model (plane: a + b·s + c·t; line: a + b·s) plus a bend β·max(0, ē − e),
/// e each reading's distance from the edge the support approaches
/// (edge_distance_m, face coordinates, metres: plane the nearer edge, line the
/// vertical edge; ē their mean), so that the
/// model's plane or line describes the readings farther from the edge. δ,
/// that model's depth at the corner relative to the plain fit's, is the
/// corner's shift; its variance σ_δ² follows from the same fit (scaled by
/// max(1, σ₀²/σ²) so that relief counts as noise). Since a rounded edge only
/// removes material, only δ in front of the plain fit is a shift; the
/// returned bias along the view ray (instrument frame, metres) has the length
/// sqrt(max(0, δ² − σ_δ²)) (the unbiased estimate of the squared shift) and
/// is zero otherwise. nullopt for point models, differing sizes, too few
/// readings or a degenerate design (readings at one edge distance).
std::optional<Eigen::Vector3d> rounded_edge_shift(CornerModel model, const Direction& target,
                                                  std::span<const CornerObservation> readings,
                                                  std::span<const double> edge_distance_m,
                                                  const SensorUncertainty& sensor);

/// How far the face right next to the corner lies off a fitted line or
/// plane (the probes' Type B term, probe_offset_shift). The three probes 1–2
/// probe offsets inside the face observe the surface where a line or plane
/// fitted farther out is extrapolated to the corner and where its own
/// residuals say nothing (relief between the fit and the corner, a facet, a
/// rounded edge). Each probe's offset from the
/// model along its own ray, e_i = t_model,i − d_i (positive: the probe lies in
/// front of the model; t_model as in check_probes_not_in_front), is averaged,
/// ē = (1/3) Σ e_i, with variance σ_ē² = Σ σ_d,i² / 9 + max(1, σ₀²/σ²)·σ̄_model²:
/// the shots' noise averages down, the model's error at three neighbouring
/// rays does not (taken as fully correlated; σ̄_model the mean of the model's
/// a-priori σ along the probes' rays, scaled like the fit's covariance).
struct ProbeOffset {
  double mean_m = 0.0;   ///< ē, metres along the probes' rays
  double sigma_m = 0.0;  ///< σ_ē
};
/// nullopt for point models, no probes or a degenerate model.
std::optional<ProbeOffset> probe_offset(CornerModel model, std::span<const CornerObservation> readings,
                                        std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                                        double variance_factor);

/// Which probe offsets probe_offset_shift takes for a model error.
enum class ProbeOffsetSide {
  /// Robust methods where the edge may be rounded (robust_plane; robust_line
  /// unless its profile is straight up to its first shot): probes in front of
  /// the model only (ē > 0). They extrapolate the flat part past an edge that
  /// may be rounded, and a rounded edge only removes material, so probes
  /// behind the model are expected there; probes in front mean the model lies
  /// behind the face.
  in_front,
  /// Plain line and plane methods, and robust_line on a profile that shows a
  /// sharp edge: either side, but only an offset significant
  /// at alpha, |ē| > z·σ_ē (two-sided normal limit). They take every reading
  /// as one line or plane, so relief between the fit and the corner shows as
  /// probes off it either way. ē contains the model's own error at the probes,
  /// which is the corner's error the covariance already states, so an offset
  /// within the noise is no evidence of a model error (counted anyway, the term
  /// grows exactly where the corner's error is large: planar support_line
  /// covered 0.997 at 2σ); under the model the term enters in a share alpha of
  /// the results.
  significant_either,
};

/// The Type B term from the probes (JCGM 100:2008, 4.3): under the model
/// E[ē²] = σ_ē², so sqrt(max(0, ē² − σ_ē²)) is the unbiased estimate of the
/// model's squared offset next to the corner (as rounded_edge_shift's). It
/// enters along the view ray, towards where the probes lie (their rays are
/// within 2 probe offsets of the view ray, so a range offset there is one at
/// the corner); zero for an offset `side` does not count. A covariance term,
/// not a check.
Eigen::Vector3d probe_offset_shift(const ProbeOffset& offset, const Direction& target, ProbeOffsetSide side,
                                   double alpha);

/// The job failure of a failed verdict: the code of the first failed check in
/// the order edge_*, depth_step_*, sigma0_ratio, profile_agreement,
/// corner_behind_face / probes_not_in_front, fit_at_corner
/// (corner_check_shot.hpp); data
/// {"integrity", "failed", "advice"}; `withheld` the estimate not reported.
CornerFailure integrity_failure(const Integrity& integrity, CornerMethod method,
                                std::shared_ptr<const CornerResult> withheld);

}  // namespace tachy::core
