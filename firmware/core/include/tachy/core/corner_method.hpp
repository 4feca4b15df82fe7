// SPDX-License-Identifier: Apache-2.0
// Assisted corner measurement (thesis ch. 5): the vocabulary shared by the
// estimators (corner_estimate.hpp), the support planner
// (corner_support_plan.hpp) and the step-by-step procedure
// (corner_procedure.hpp) that the device job and tachy-lab both drive.
//
// Frame: the instrument frame of eqn. 4.4 (x = d·sinV·sinHz, y = d·sinV·cosHz,
// z = d·cosV), metres; angles in radians. The corner's view ray starts at the
// instrument origin (the simplified spherical model the thesis uses in 5.1).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "tachy/core/integrity.hpp"
#include "tachy/core/pointing_cost.hpp"

namespace tachy::core {

/// The five methods of thesis 5.1 (fig. 5.2) and the two robust variants the
/// thesis names as future work (5.3).
enum class CornerMethod {
  direct,         ///< 5.1.1: shoot at the corner itself
  nearby,         ///< 5.1.1: shoot at a point just inside the face, take that point
  support_point,  ///< 5.1.2, eqn. 5.2: the corner's angles with the nearby point's distance
  support_line,   ///< 5.1.3, eqns. 5.3–5.7: view ray against a least-squares line along an edge
  support_plane,  ///< 5.1.4, eqns. 5.8–5.12: view ray against a least-squares plane of the face
  robust_line,    ///< RANSAC line + LS refit, in a neighbourhood, clearance from a cross profile
  robust_plane,   ///< RANSAC plane + LS refit, in a neighbourhood, ≥ 2 footprints from the edges
};

std::string_view to_string(CornerMethod method);
std::optional<CornerMethod> corner_method_from_string(std::string_view name);
/// Every method, in the order above.
const std::vector<CornerMethod>& all_corner_methods();
bool is_line_method(CornerMethod m);
bool is_plane_method(CornerMethod m);
bool is_robust_method(CornerMethod m);

/// Where the measurable face lies around the corner's line of sight: the
/// quadrant of the (Hz, V) image between the corner's horizontal edge (a line
/// of constant V through it) and its vertical edge (constant Hz). hz_side −1:
/// the face extends towards smaller Hz (to the left, Hz is clockwise);
/// v_side +1: towards larger V (downwards). The board's top right corner seen
/// from the front is "lower_left".
struct CornerFace {
  int hz_side = -1;
  int v_side = +1;
};

/// "lower_left", "lower_right", "upper_left", "upper_right".
std::optional<CornerFace> corner_face_from_string(std::string_view name);
std::string to_string(const CornerFace& face);

/// The profile's sensor uncertainties (GUM, JCGM 100:2008; thesis eqns. 4.13
/// and 5.14): u_c(d) = sqrt(u_a² + (d·u_p)²) for the EDM, one σ for each
/// encoder reading.
struct SensorUncertainty {
  double angle_sigma_rad = 0.0;
  double distance_ua_m = 0.0;  ///< additive part u_a
  double distance_up = 0.0;    ///< proportional part u_p (10 ppm = 10e-6)

  double distance_sigma_m(double distance_m) const;
};

/// Radius of the EDM spot on a surface square to the beam: the larger
/// semi-axis of the 1/e² footprint, r(d) = exit_radius + d·tan(half divergence).
struct BeamFootprint {
  double exit_radius_m = 1.5e-3;
  double half_divergence_rad = 0.17e-3;

  double radius_m(double distance_m) const;
};

/// Why a shot was taken.
enum class CornerShotRole {
  target,   ///< at the corner itself (direct)
  probe,    ///< planning: distance and local face geometry
  nearby,   ///< the nearby / support point
  profile,  ///< robust_line: the cross profile that finds the straight part of the face
  support,  ///< a support point of a line or plane
  edge,     ///< integrity: just across one of the corner's edges, outside the face
  check,    ///< integrity: on the plain support line next to the corner, not in the fit
};
std::string_view to_string(CornerShotRole role);

/// One reading of the instrument (encoder angles and slope distance).
struct CornerObservation {
  double hz_rad = 0.0;
  double v_rad = 0.0;
  double distance_m = 0.0;
};

struct CornerShot {
  CornerShotRole role = CornerShotRole::support;
  Direction aimed;                               ///< where the procedure pointed
  std::optional<CornerObservation> observation;  ///< nullopt: no target
};

struct CornerOptions {
  CornerMethod method = CornerMethod::support_plane;
  Direction target;  ///< the corner's direction (from the user, a pixel, or a model)
  /// Required when support directions are chosen automatically.
  std::optional<CornerFace> face;
  /// Support directions chosen by the user (the thesis' flows): support_point
  /// and nearby use the first, lines need ≥ 2, planes ≥ 3. Empty: chosen
  /// automatically inside the face.
  std::vector<Direction> support;
  /// Automatic support points (0: the method's default; see corner_support_plan.hpp).
  std::size_t support_count = 0;
  SensorUncertainty sensor;
  /// Standard uncertainty of the target direction itself, per axis (a picked
  /// pixel: about half a pixel's angle). Propagated like the sensor terms.
  double target_sigma_rad = 0.0;
  BeamFootprint footprint;

  /// Distance of the nearby point from the corner, along the face's bisector,
  /// metres. 0: √2 · plain clearance (the beam centre one clearance inside both
  /// edges). The thesis' MCS uses 2.5 mm (Table 5.3).
  double nearby_offset_m = 0.0;
  /// Plain methods: support points stay this many footprint radii from the
  /// edges (Table 5.3: 2.5 mm, its footprint radius at 10 m).
  double plain_clearance_footprints = 1.0;
  /// Robust methods: ≥ 2 footprints from the edges.
  double robust_clearance_footprints = 2.0;
  /// Plain support line/plane: the region support points are drawn in (Table 5.3).
  double roi_radius_m = 0.5;
  /// Robust methods: support points within this distance of the corner.
  /// 75 mm keeps them on the structure next to the corner (e.g. inside the
  /// first 80 mm cell of the thesis' uneven target) yet reaches well past a
  /// 30 mm fillet.
  double neighbourhood_radius_m = 0.075;
  /// First planning shot, this angle inside the face along its bisector.
  double probe_offset_rad = 2e-3;
  /// The false-alarm rate of every statistical integrity test of the
  /// corner (corner_integrity.hpp): a good corner is refused by one test in
  /// 1/alpha.
  double false_alarm_rate = kIntegrityFalseAlarmRate;
  /// Refuse a line or plane whose residuals fail the variance factor test
  /// (surface_not_planar). Off: the test is not made, the covariance still
  /// grows with the residuals (corner_integrity.hpp).
  bool planarity_check = true;
  /// Plain methods draw automatic support points uniformly in the ROI (as the
  /// thesis' users picked them) from std::mt19937_64(seed).
  std::uint64_t seed = 1;
};

struct CornerResult;

/// A stable error code ("no_target", "surface_not_planar", "mixed_target",
/// "face_mismatch", "degenerate_geometry", "invalid_options") with a message
/// and details. An integrity refusal's data is {"integrity", "failed",
/// "advice"} (corner_integrity.hpp).
struct CornerFailure {
  CornerFailure() = default;
  CornerFailure(std::string code_, std::string message_, nlohmann::json data_ = nlohmann::json::object(),
                std::shared_ptr<const CornerResult> withheld_ = nullptr)
      : code(std::move(code_)), message(std::move(message_)), data(std::move(data_)), withheld(std::move(withheld_)) {}

  std::string code;
  std::string message;
  nlohmann::json data = nlohmann::json::object();
  /// An integrity refusal: the estimate that was not reported, for studies
  /// that measure what the checks refuse (never sent to a client).
  std::shared_ptr<const CornerResult> withheld;
};

struct CornerResult {
  CornerMethod method = CornerMethod::direct;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< instrument frame, metres
  /// GUM first-order covariance of `point` (m²), from the sensor terms;
  /// for support_point after automatic probes also the Type B term of eqn.
  /// 5.2's range difference (corner_estimate.hpp, support_point_bias); for
  /// lines and planes scaled by the a-posteriori variance factor and with the
  /// Type B term of the surface's relief (corner_integrity.hpp).
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  /// sqrt(trace(covariance)): the RMS length of the 3D error, metres.
  double sigma_m = 0.0;
  /// Fit residuals of the support points used (line: distance ≥ 0; plane:
  /// signed), metres, in the order of `support_indices`.
  std::vector<double> residuals_m;
  std::vector<std::size_t> support_indices;  ///< into `shots`: the points the fit used
  std::vector<std::size_t> outlier_indices;  ///< into `shots`: support points RANSAC rejected
  std::vector<CornerShot> shots;             ///< every shot, in order
  /// Mean distance of the used support (or nearby/target) points from `point`.
  double support_distance_m = 0.0;
  /// nearby: the measured nearby point before its offset from the corner was
  /// corrected (the thesis' result, eqn. 4.4 of the nearby shot); else `point`.
  Eigen::Vector3d uncorrected_point = Eigen::Vector3d::Zero();
  /// The checks the result passed (corner_integrity.hpp).
  Integrity integrity;
};

}  // namespace tachy::core
