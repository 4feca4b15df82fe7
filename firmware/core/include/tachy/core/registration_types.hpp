// SPDX-License-Identifier: Apache-2.0
// Shared vocabulary of the CAD registration (thesis ch. 6): measured points,
// poses with their degrees of freedom, errors with stable codes, and the
// error metrics e_t, e_r of eqn. 6.12.
//
// Frames: p_instrument is the instrument frame of eqn. 4.4 (x east, y north at
// Hz = 0, z up); p_cad the CAD model's frame (metres, z up after import).
// A pose T_cad_instrument maps instrument coordinates into the CAD frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <variant>

#include "tachy/core/pointing_cost.hpp"

namespace tachy::core {

/// Why a registration step failed. Codes are stable (clients match on them):
/// invalid_params, no_cad_model, not_a_corner, ambiguous_corner, no_cad_corner,
/// too_few_points, degenerate_geometry, no_visible_surfaces, icp_diverged.
struct RegistrationError {
  std::string code;
  std::string message;
  nlohmann::json data = nlohmann::json::object();  ///< what was found, for the client
};

template <class T>
using RegistrationResult = std::variant<T, RegistrationError>;

/// One reflectorless shot as the registration sees it: the reading and the
/// point it gives in the instrument frame (eqn. 4.4).
struct MeasuredPoint {
  double hz_rad = 0.0;
  double v_rad = 0.0;
  double distance_m = 0.0;
  Eigen::Vector3d p_instrument = Eigen::Vector3d::Zero();
};

/// Builds a MeasuredPoint from a reading through the one polar converter.
MeasuredPoint measured_point(double hz_rad, double v_rad, double distance_m);

/// Degrees of freedom of a pose estimate. A levelled instrument (the usual
/// case, thesis §7.1's 2½D suggestion) only needs position and heading.
enum class PoseDof { k4, k6 };

std::string_view to_string(PoseDof dof);
std::optional<PoseDof> pose_dof_from_string(std::string_view text);

/// Heading of a pose: the CAD azimuth of the instrument's Hz = 0 direction,
/// clockwise from CAD +y like Hz itself, in [0, 2π).
double heading_rad(const Eigen::Isometry3d& T_cad_instrument);

/// The pose as JSON: {"position":[x,y,z], "heading_rad", "rotation":[[...]x3],
/// "quaternion_wxyz":[...]}.
nlohmann::json pose_json(const Eigen::Isometry3d& T_cad_instrument);

/// Registration error of one test (eqn. 6.12 before the RMS): the distance
/// between the true and the estimated station positions, and the angle of
/// the minimum rotation between the two frames (axis-angle of R_trueᵀ·R_est).
struct PoseError {
  double translation_m = 0.0;
  double rotation_rad = 0.0;
};

PoseError pose_error(const Eigen::Isometry3d& T_true, const Eigen::Isometry3d& T_estimated);

}  // namespace tachy::core
