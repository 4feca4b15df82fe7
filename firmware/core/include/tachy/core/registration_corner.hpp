// SPDX-License-Identifier: Apache-2.0
// Local Manhattan-like corner estimation from an ordered sparse point cloud
// (thesis §6.1.3), step by step as the thesis describes it:
//   1. the circular scan (eqn. 6.2, core/scan_paths.hpp) gives points in order;
//      they are read as a closed 3D polygon K = (x₁ … x_N, x₁);
//   2. interior angles αᵢ (eqn. 6.3), reduced by the systematic angle
//      α_s = 2π/(N_s + 1) (eqn. 6.4);
//   3. peak detection with non-maximum suppression of successive points
//      (Alg. 1, α_thr = π/4), then greedy suppression of peaks closer than
//      four points (Alg. 2) so that no group has fewer than three points;
//   4. EM on the connected groups: E-step by k-means (eqn. 6.5: a point joins
//      the nearest plane among its own group and the two groups next to it in
//      scan order), M-step least-squares plane fit per group and merging of
//      adjacent groups on the same plane;
//   5. a RANSAC plane per group (inlier count N(l)); where the peak detection
//      left two planes in one group (an edge seen at a grazing angle turns the
//      polygon by less than α_thr), the group's outliers are searched again
//      (sequential RANSAC), and planes found twice are merged;
//   6. corner-plane selection (eqn. 6.6, c₁ = c₂ = 0.5), among triples whose
//      intersection lies inside the scanned cone when the aim is given (the
//      most prominent plane is then the most supported one that is part of
//      such a triple);
//   7. the corner frame: origin at the planes' intersection, axes the
//      orthonormalised normals; z is the plane most aligned with the up
//      vector (eqn. 6.7, see below), turned upwards; the remaining four-fold
//      ambiguity (which normal is x, and the signs of x and y) by half-space
//      votes: the majority of the samples must lie in the positive half-spaces
//      of x and y, and (x, y, z) right-handed.
//
// Eqn. 6.7 as printed reads argmax |arccos(z·n)|, which would pick the plane
// most *perpendicular* to up (a wall); the text says the z-plane is "prominent"
// and labels it with z, i.e. its normal is the one closest to ±z. We use
// argmax |z·n| (= argmin of the angle to ±z), which is what the text means.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <cstdint>
#include <span>
#include <vector>

#include "tachy/core/registration_types.hpp"
#include "tachy/geometry/plane_fit.hpp"

namespace tachy::core {

struct CornerEstimationOptions {
  /// Alg. 1's α_thr (thesis: π/4, experimentally determined).
  double peak_threshold_rad = 0.7853981633974483;
  /// Alg. 2: a peak is kept when it follows the previous kept one by more
  /// than this many points (thesis: 3).
  std::size_t min_peak_gap = 3;
  /// EM iterations at most; EM also ends when no assignment changes.
  int max_em_iterations = 20;
  /// M-step merging of adjacent groups: normals within this angle and the
  /// smaller group's points within merge_distance_m of the larger's plane.
  double merge_angle_rad = 0.1745329251994330;  // 10°
  double merge_distance_m = 0.02;
  /// RANSAC inlier distance of step 5, metres: 3σ of the thesis' n1 noise
  /// at 10 m plus room for as-built rounding near the edges.
  double ransac_inlier_m = 0.005;
  std::uint64_t ransac_seed = 0x6c6f63616c63726eULL;
  /// Inliers a second or third RANSAC plane of one group needs (step 5).
  std::size_t min_extra_plane_inliers = 5;
  /// Eqn. 6.6 weights.
  double c1 = 0.5;
  double c2 = 0.5;
  /// Below this span |(nᵢ × nⱼ)·n_k| the three best planes are no corner
  /// (e.g. two parallel walls): a Manhattan corner has 1.
  double min_span = 0.5;
  /// The up vector in the instrument frame (a levelled instrument: +z).
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();
  /// Where the user aimed (the scan's centre, unit vector, instrument frame)
  /// and how far from it the corner may lie (the scan radius). When set, a
  /// triple of planes whose intersection lies outside that cone is no
  /// candidate of eqn. 6.6: an occluder in front of part of the scan (a
  /// pillar) gives a plane that is orthogonal to the others but meets them
  /// far from where the user aimed.
  std::optional<Eigen::Vector3d> aim;
  double max_aim_angle_rad = 0.0;
};

/// One detected plane and the points that support it.
struct DetectedPlane {
  geometry::Plane plane;
  std::vector<std::size_t> group_points;  ///< indices into the input, after EM
  std::vector<std::size_t> inliers;       ///< RANSAC inliers, indices into the input
};

/// A local corner frame: origin and right-handed orthonormal axes (columns
/// x, y, z) in some frame (instrument or CAD).
struct CornerFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  Eigen::Matrix3d axes = Eigen::Matrix3d::Identity();
  /// T_frame_corner: maps corner-frame coordinates into the frame.
  Eigen::Isometry3d pose() const;
};

/// Everything the estimation found, also when it is not a corner.
struct CornerDiagnostics {
  std::vector<double> interior_angles_rad;   ///< αᵢ of eqn. 6.3, per point
  std::vector<double> reduced_angles_rad;    ///< α̃ᵢ of eqn. 6.4
  std::vector<std::size_t> peaks;            ///< Alg. 1 output
  std::vector<std::size_t> filtered_peaks;   ///< Alg. 2 output
  std::vector<int> labels;                   ///< final group of each point (−1: none)
  int em_iterations = 0;
  std::vector<DetectedPlane> planes;         ///< one per final group with a RANSAC plane
  std::array<std::size_t, 3> selected{};     ///< indices into planes (x, y, z order once labelled)
  double span = 0.0;                         ///< C₁ of the selection
  double fitness = 0.0;                      ///< C_c of the selection
};

struct MeasuredCorner {
  CornerFrame frame;  ///< instrument frame
  /// The three planes in x, y, z order (normals signed like the axes).
  std::array<DetectedPlane, 3> planes;
  /// Half-space votes for +x and +y (points with a positive coordinate
  /// against those with a negative one), after the signs were chosen.
  std::array<int, 2> votes_positive{};
  std::array<int, 2> votes_negative{};
  CornerDiagnostics diagnostics;
};

/// Interior angles of the closed polygon (eqn. 6.3); a repeated point
/// (zero-length edge) gives angle 0 there. Needs ≥ 3 points.
std::vector<double> interior_angles(std::span<const Eigen::Vector3d> points);

/// Eqn. 6.4 with α_s = 2π/(scan_points + 1).
std::vector<double> reduce_angles(std::span<const double> angles_rad, std::size_t scan_points);

/// Alg. 1, exactly: a point above the threshold is a peak unless the point
/// before it was one.
std::vector<std::size_t> detect_peaks(std::span<const double> reduced_angles_rad, double threshold_rad);

/// Alg. 2 with the list boundary handled cyclically (the polygon is closed):
/// a peak survives when it is more than min_gap points after the previously
/// kept one, the first peak counting from the last one minus N; afterwards
/// the last kept peak is dropped if it is within min_gap of the first (wrap).
std::vector<std::size_t> suppress_peaks(std::span<const std::size_t> peaks, std::size_t point_count,
                                        std::size_t min_gap);

/// The whole of §6.1.3 on ordered points (misses already removed, order
/// kept). `scan_points` is N_s of the path (for α_s). Errors: too_few_points
/// (< 9 points: three planes of three), not_a_corner (fewer than three
/// planes, or three that span no corner; data lists the planes found),
/// ambiguous_corner (a tied half-space vote).
RegistrationResult<MeasuredCorner> estimate_corner(std::span<const Eigen::Vector3d> points_instrument,
                                                   std::size_t scan_points,
                                                   const CornerEstimationOptions& options = {});

/// Labels and orients three planes meeting in a corner as step 7 does, from
/// points that vote for the half-spaces (for the measured corner: the
/// samples; for a CAD corner: points of its polygons near the corner).
/// Errors: degenerate_geometry (planes without a unique intersection),
/// ambiguous_corner (a tied vote).
RegistrationResult<CornerFrame> corner_frame_from_planes(const std::array<geometry::Plane, 3>& planes,
                                                         std::span<const Eigen::Vector3d> voters,
                                                         const Eigen::Vector3d& up,
                                                         std::array<std::size_t, 3>* order = nullptr,
                                                         std::array<int, 2>* votes_positive = nullptr,
                                                         std::array<int, 2>* votes_negative = nullptr);

/// JSON of the diagnostics (angles, peaks, groups, planes with inlier counts).
nlohmann::json corner_diagnostics_json(const CornerDiagnostics& d);

}  // namespace tachy::core
