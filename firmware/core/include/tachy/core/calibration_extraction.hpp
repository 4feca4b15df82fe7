// SPDX-License-Identifier: Apache-2.0
// Instrument model extraction, step 2: the greedy DH workflow of thesis
// secs. 3.1.3–3.1.11 on recorded calibration samples.
//
//  1. Circular feature per joint (eqns. 3.7–3.13) of the IP_DIST points at
//     1 m, normal sign from the sample order (3.14): the joint axes L₁, L₂.
//  2. First link frame (3.22, 3.23): z₁ on L₁, origin at the joint-1 circle's
//     centre, x₁ the base x projected normal to z₁ (y when x₀ ∥ z₁).
//  3. Frame 2 (3.15–3.21, 3.24): origin at the common normal's foot on L₂,
//     x₂ = z₁ × z₂ / ‖z₁ × z₂‖. The thesis switches x₂ to the common normal
//     direction q_t − q_s for skew axes; that vector is ± the same one, and
//     a case split on a distance threshold would flip the sign of x₂ (and of
//     a₁) under noise, so the cross product is used in every non-parallel
//     case and a₁ comes out signed. The frame is taken at the joint-2
//     sweep's mean recorded φ, which the joint-1 γ offset then accounts for.
//  4. DH parameters of link 1 (3.25; a₁ along x₂, the frame's x that the
//     link's Tx(a) acts along in eqn. 3.2). The last frame coincides with
//     frame 2 at θ = 0 (3.26): link 2 is (0, 0, 0, 0).
//  5. Base transform M_B = [x₁ y₁ z₁ | o₁] (3.27, 3.28).
//  6. Tool transforms (3.29–3.44) by the rigid fit of A.15–A.21 over every
//     estimation sample at once (eqn. 3.32 allows N ≥ 3 correspondences):
//     camera points x₁, x₁ + x̂, x₁ + ŷ (3.35) against their camera-frame
//     positions, which are taken from the intrinsics exactly instead of the
//     d_CAM ≈ 1 approximation of eqn. 3.37; EDM points d₁, d₁ + x_EDM, d₂
//     (3.43) against (0 0 1), (1 0 1), (0 0 2).
#pragma once

#include <span>

#include "tachy/core/calibration_plan.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/circle_fit.hpp"
#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/line_geometry.hpp"
#include "tachy/geometry/statistics.hpp"

namespace tachy::core {

struct GreedyExtraction {
  geometry::DhModel model;
  geometry::CircleFit joint1;              ///< circular feature of joint 1 (eqn. 3.13)
  geometry::CircleFit joint2;              ///< of joint 2, at the sweep's φ
  geometry::LineClosestPoints joint_axes;  ///< common normal of L₁ and L₂ (3.21)
  double camera_fit_rms_m = 0.0;           ///< residual of the camera tool's rigid fit
  double edm_fit_rms_m = 0.0;              ///< of the EDM tool's
};

/// Runs the workflow on the estimation samples (sets joint1 and joint2, in
/// recorded order; cross-validation samples are ignored). Errors: fewer than
/// kMinCalibrationSamplesPerJoint samples of a joint (kTooFewPoints), a circle
/// that cannot be fitted (its FitError, with the joint named), parallel joint
/// axes (kInvalidArgument: not a theodolite), a degenerate tool fit.
geometry::FitResult<GreedyExtraction> extract_dh_model(std::span<const CalibrationSample> samples,
                                                       const geometry::CameraModel& camera);

}  // namespace tachy::core
