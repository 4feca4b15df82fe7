// SPDX-License-Identifier: Apache-2.0
// Coarse registration (thesis §6.1.1–6.1.3): the pose from ≥ 3 point pairs
// (eqn. 6.1, Kabsch/Horn) and from a measured corner matched to a CAD corner
// selected by vertex, by a point near it, or by three faces (fig. 6.4 a–c).
// Each in 6-DoF, or in 4-DoF (x, y, z, heading) for a levelled instrument —
// the 2½D formulation the thesis proposes as future work (§7.1).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <span>
#include <variant>
#include <vector>

#include "tachy/core/registration_cad.hpp"
#include "tachy/core/registration_corner.hpp"
#include "tachy/core/registration_types.hpp"

namespace tachy::core {

struct PoseEstimate {
  Eigen::Isometry3d T_cad_instrument = Eigen::Isometry3d::Identity();
  PoseDof dof = PoseDof::k6;
  std::vector<double> residuals_m;  ///< per pair/axis point, input order
  double rms_m = 0.0;
};

/// Eqn. 6.1 on pairs (p_instrument[i], p_cad[i]). 4-DoF rotates about the
/// vertical only (2-D Kabsch on the horizontal components). Errors:
/// too_few_points (< 3), invalid_params (size mismatch, non-finite),
/// degenerate_geometry (collinear or coincident pairs).
RegistrationResult<PoseEstimate> pose_from_point_pairs(std::span<const Eigen::Vector3d> p_instrument,
                                                       std::span<const Eigen::Vector3d> p_cad, PoseDof dof);

/// Fig. 6.4: how the user picks the CAD corner.
struct CornerByVertex {
  Eigen::Vector3d p_cad;  ///< a model vertex; searched within kVertexPickRadius_m
};
struct CornerNearPoint {
  Eigen::Vector3d p_cad;  ///< a point in the corner's area
  double radius_m = 0.5;  ///< search radius for the corner vertex, > 0
};
struct CornerByFaces {
  std::array<std::uint32_t, 3> polygons{};  ///< polygon ids (CadModel::polygons)
};
using CadCornerSelection = std::variant<CornerByVertex, CornerNearPoint, CornerByFaces>;

inline constexpr double kVertexPickRadius_m = 0.05;

struct CadCorner {
  CornerFrame frame;                         ///< CAD frame
  std::array<std::uint32_t, 3> polygons{};   ///< in x, y, z order
};

struct CadCornerOptions {
  /// Radius around the corner within which points of its three polygons
  /// vote for the half-spaces (step 7 of §6.1.3, "each vertex of the
  /// selection votes"); about the scan's footprint.
  double vote_radius_m = 0.5;
  /// A polygon touches a corner vertex when it passes within this distance.
  double touch_tolerance_m = 1e-3;
  double min_span = 0.5;  ///< as CornerEstimationOptions::min_span
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ();  ///< the CAD's up vector
};

/// Resolves a selection to a labelled CAD corner frame. Errors: invalid_params
/// (unknown polygon id, bad radius), no_cad_corner (no vertex with three
/// spanning polygons near the point; data lists what was near),
/// degenerate_geometry, ambiguous_corner.
RegistrationResult<CadCorner> select_cad_corner(const CadModel& cad, const CadCornerSelection& selection,
                                                const CadCornerOptions& options = {});

/// The pose aligning a measured corner frame with a CAD one: T·measured =
/// cad, through eqn. 6.1 on the frames' origin and axis tips (exact for
/// orthonormal frames). 4-DoF keeps the rotation about the vertical only.
PoseEstimate pose_from_corners(const CornerFrame& measured_instrument, const CornerFrame& cad, PoseDof dof);

/// The thesis' optional last step of §6.1.3 ("ICP can be applied to the
/// selected corner and the measured samples"): Gauss–Newton on the
/// point-to-plane distances of the corner scan's inliers to the CAD corner's
/// three planes (each point keeps the plane it was an inlier of). It fits the
/// Manhattan corner as a whole: the tilt comes from the best-spread plane
/// (usually the ceiling or floor) instead of from each wall's short extent.
/// `points[k]` are the instrument-frame points of plane k (x, y, z order of
/// the CAD corner). Returns the refined pose (unchanged when fewer than
/// 6 points or the equations are singular).
PoseEstimate refine_pose_on_corner(const PoseEstimate& initial, const CadCorner& cad,
                                   const std::array<std::vector<Eigen::Vector3d>, 3>& points, int iterations = 10);

}  // namespace tachy::core
