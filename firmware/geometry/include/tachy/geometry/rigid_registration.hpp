// SPDX-License-Identifier: Apache-2.0
// Rigid transform between two ordered point sets (Arun/Kabsch, thesis eqns.
// A.15–A.21): the manual registration from ≥ 3 point pairs (§6.1.1) and the
// frame-to-frame fits of the DH extraction (eqns. 3.27–3.28, A.22).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <span>
#include <vector>

#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

struct RigidRegistration {
  /// Maps a-coordinates into b: b ≈ T_b_a·a (the R, t of eqns. A.15, A.21).
  /// The rotation is proper (det = +1) whatever the data.
  Eigen::Isometry3d T_b_a = Eigen::Isometry3d::Identity();
  std::vector<double> residuals_m;  ///< ‖T_b_a·aᵢ − bᵢ‖ per pair, input order
  double rms_m = 0.0;
  double max_residual_m = 0.0;
  /// Singular values of the cross-covariance H (eqn. A.17), m², descending.
  Eigen::Vector3d cross_covariance_singular_values = Eigen::Vector3d::Zero();
  /// True when the data prefer a reflection: the det term of eqn. A.19 had
  /// to act, H has rank 3 (σ₃ > kDegenerateSpreadRatio·σ₁; for planar sets
  /// the flip is harmless and expected) and the best reflection would remove
  /// more than half of the residual sum of squares (it would remove 4σ₃).
  /// Usually means mirrored coordinates or mismatched pairs.
  bool reflection_rejected = false;
};

/// Least-squares rigid transform with T_b_a·p_a[i] ≈ p_b[i].
///
/// Degeneracy, with the relative threshold kDegenerateSpreadRatio (1e-9) of
/// plane_fit.hpp: a set whose centred coordinates have second singular value
/// ≤ ratio × first is collinear (rotation about that line undetermined); a
/// cross-covariance with σ₂ ≤ ratio × σ₁ has no unique rotation either
/// (reported as collinear: the pairs span no plane jointly).
/// Errors: empty, fewer than 3 pairs, size mismatch, non-finite, coincident,
/// collinear.
FitResult<RigidRegistration> fit_rigid_transform(std::span<const Eigen::Vector3d> p_a,
                                                 std::span<const Eigen::Vector3d> p_b);

}  // namespace tachy::geometry
