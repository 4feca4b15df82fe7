// SPDX-License-Identifier: Apache-2.0
// The integrity verdicts of the registration steps (core/integrity.hpp): the
// checks a corner registration, a refinement (ICP) and a point-pair
// registration must pass before their pose may be installed as the station
// pose. A wrong pose with a small stated uncertainty is the worst outcome of
// a registration; every check below looks at one way of getting there.
//
// The a-priori σ of a residual is that of the shot projected on the surface
// normal (encoder and EDM σ of core::SensorUncertainty, propagated through
// the polar converter of eqn. 4.4) combined with the stated deviation of the
// CAD surfaces from the built ones (model_sigma_m). Statistical limits use
// the false-alarm rate alpha; geometric ones state their tolerance in the
// check's `basis`.
//
// Check names (stable, clients match on them):
//   corner:  plane_points, plane_orthogonality, corner_fit_sigma0_ratio,
//            tilt_rad (4-DoF only), blocked_sight_lines, off_model_fraction
//   refine:  converged, sigma0_ratio, rejected_fraction, normal_condition,
//            position_sigma_m, rotation_sigma_rad, blocked_sight_lines
//   points:  sigma0_ratio, blocked_sight_lines
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <vector>

#include "tachy/core/corner_method.hpp"
#include "tachy/core/integrity.hpp"
#include "tachy/core/registration_cad.hpp"
#include "tachy/core/registration_coarse.hpp"
#include "tachy/core/registration_icp.hpp"

namespace tachy::core {

struct RegistrationIntegrityOptions {
  /// A-priori σ of one shot (on the device: app::shot_uncertainty).
  SensorUncertainty sensor;
  /// How closely the CAD surfaces match the built ones away from edges, 1σ,
  /// metres: a model drawn from a survey of the room.
  double model_sigma_m = 1e-3;
  /// register.points: how precisely a CAD point is picked and aimed at, 1σ
  /// per axis, metres (a room corner aimed at by eye through the telescope,
  /// rounded as-built edges of up to 30 mm radius).
  double point_sigma_m = 0.02;
  double false_alarm_rate = kIntegrityFalseAlarmRate;
  /// The accuracy a good refinement verdict stands for (position, rotation).
  double tolerance_m = 0.01;
  double tolerance_rad = 1e-3;
  /// Fewest points per corner plane in the corner fit.
  std::size_t min_plane_points = 4;
  /// Largest share of refinement samples the robust ICP may reject.
  double max_rejected_fraction = 0.25;
  /// A sight line is tested up to this distance short of its point, and a
  /// surface within this distance of the point's plane does not block it
  /// (the point's own surface seen at a grazing angle), metres.
  double sight_margin_m = 0.05;
  /// A corner scan's point farther than this from every CAD surface under
  /// the corner's pose is off the model, metres: a 30 mm as-built rounding
  /// lies up to 12 mm inside the CAD's sharp edge, and the corner pose
  /// itself is good to millimetres (docs/results.md).
  double off_model_m = 0.02;
  /// Largest share of a corner scan's points off the model.
  double max_off_model_fraction = 0.25;
};

/// σ of a shot's point along a unit normal (instrument frame), metres: the
/// encoder and EDM σ propagated through eqn. 4.4, combined with model_sigma_m.
double normal_sigma_m(const SensorUncertainty& sensor, double model_sigma_m, const Eigen::Vector3d& p_instrument,
                      const Eigen::Vector3d& normal_instrument);

/// Number of points whose sight line from `station_cad` (stopped
/// `margin_m` short of the point) crosses a CAD surface whose plane the
/// point does not lie on (within `margin_m`): a point the instrument
/// measured cannot lie behind a wall of the model.
std::size_t blocked_sight_lines(const CadModel& cad, const Eigen::Vector3d& station_cad,
                                std::span<const Eigen::Vector3d> points_cad, double margin_m);

/// Verdict of a corner registration (§6.1.3, the frame match and the corner
/// fit). `plane_points[k]` are the points the corner fit used on the CAD
/// corner's plane k (x, y, z order, instrument frame); the planes are fitted
/// again from them for the angle checks.
/// `scan_points` are all points of the scan (instrument frame).
Integrity corner_registration_integrity(const CadModel& cad, const CadCorner& cad_corner, const PoseEstimate& pose,
                                        const std::array<std::vector<Eigen::Vector3d>, 3>& plane_points,
                                        std::span<const Eigen::Vector3d> scan_points,
                                        const RegistrationIntegrityOptions& options);

/// Verdict of a refinement (§6.1.7): the ICP result against its a-priori σ
/// and the geometry of its samples.
Integrity refine_integrity(const CadModel& cad, const IcpResult& icp, const RegistrationIntegrityOptions& options);

/// Verdict of a pose from point pairs (eqn. 6.1).
Integrity point_pairs_integrity(const CadModel* cad, const PoseEstimate& pose,
                                std::span<const Eigen::Vector3d> p_instrument, std::span<const Eigen::Vector3d> p_cad,
                                const RegistrationIntegrityOptions& options);

/// What a user can do about the failed checks of a registration verdict
/// (one sentence per failed check, duplicates dropped).
std::string registration_advice(const Integrity& integrity);

}  // namespace tachy::core
