// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/instrument_model.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <cmath>

#include "tachy/geometry/angles.hpp"

namespace tachy::core {
namespace {

/// The angle between two unit vectors, accurate for tiny angles (acos is not).
double angle_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b));
}

AimResult face_one_solution(double hz_rad, double v_rad, double residual, int iterations) {
  if (!(v_rad >= 0.0 && v_rad <= geometry::kPi)) {
    return AimError{"outside_face_one",
                    fmt::format("the corrected line of sight reaches this direction only at V = {} rad, outside face I "
                                "[0, π]",
                                v_rad)};
  }
  return AimSolution{geometry::wrap_two_pi(hz_rad), v_rad, residual, iterations};
}

/// A direction asked for in face II (V in (π, 2π)) is solved in face II.
AimResult solution_in_face(bool face_two, double hz_rad, double v_rad, double residual, int iterations) {
  if (!face_two) return face_one_solution(hz_rad, v_rad, residual, iterations);
  if (!(v_rad > geometry::kPi && v_rad < geometry::kTwoPi)) {
    return AimError{"outside_face_two",
                    fmt::format("the corrected line of sight reaches this direction only at V = {} rad, outside face "
                                "II (π, 2π)",
                                v_rad)};
  }
  return AimSolution{geometry::wrap_two_pi(hz_rad), v_rad, residual, iterations};
}

}  // namespace

Eigen::Vector3d InstrumentModel::point(const geometry::Polar& reading) const {
  if (!chain_) return geometry::xyz_from_polar(reading);
  return geometry::point_from_distance(*chain_, {reading.hz_rad, reading.v_rad}, reading.distance_m);
}

Eigen::Vector3d InstrumentModel::beam_origin(double hz_rad, double v_rad) const {
  if (!chain_) return Eigen::Vector3d::Zero();
  return geometry::tool_pose(*chain_, geometry::Tool::kEdm, {hz_rad, v_rad}).translation();
}

Eigen::Vector3d InstrumentModel::line_of_sight(double hz_rad, double v_rad) const {
  if (!chain_) return geometry::direction_from_angles(hz_rad, v_rad);
  return geometry::tool_pose(*chain_, geometry::Tool::kEdm, {hz_rad, v_rad}).linear().col(2);
}

AimResult InstrumentModel::aim_direction(double hz_rad, double v_rad) const {
  if (!std::isfinite(hz_rad) || !std::isfinite(v_rad)) {
    return AimError{"invalid_input", "the direction to aim at is not finite"};
  }
  const bool face_two = v_rad > geometry::kPi;
  if (!chain_) return solution_in_face(face_two, hz_rad, v_rad, 0.0, 0);
  const Eigen::Vector3d target = geometry::direction_from_angles(hz_rad, v_rad);
  // Gauss–Newton on r(q) = los(q) − target from the nominal answer: the
  // chain departs from eqn. 4.4 by fractions of a milliradian, so a few
  // steps suffice. The Jacobian is by central differences (h = 1e-6 rad
  // keeps its truncation error ~h² far below the step it guides).
  constexpr int kMaxIterations = 30;
  constexpr double kStepRad = 1e-6;
  Eigen::Vector2d q(hz_rad, v_rad);
  for (int iteration = 0; iteration <= kMaxIterations; ++iteration) {
    const Eigen::Vector3d los = line_of_sight(q.x(), q.y());
    const double residual = angle_between(los, target);
    if (residual <= kAimDirectionToleranceRad) {
      return solution_in_face(face_two, q.x(), q.y(), residual, iteration);
    }
    if (iteration == kMaxIterations) break;
    Eigen::Matrix<double, 3, 2> J;
    J.col(0) = (line_of_sight(q.x() + kStepRad, q.y()) - line_of_sight(q.x() - kStepRad, q.y())) / (2 * kStepRad);
    J.col(1) = (line_of_sight(q.x(), q.y() + kStepRad) - line_of_sight(q.x(), q.y() - kStepRad)) / (2 * kStepRad);
    // At the zenith a turn in Hz does not move the line of sight: the tiny
    // damping keeps the normal equations regular there without biasing the
    // solution elsewhere.
    const Eigen::Matrix2d normal = J.transpose() * J + 1e-12 * Eigen::Matrix2d::Identity();
    q -= normal.ldlt().solve(J.transpose() * (los - target));
  }
  return AimError{"no_convergence",
                  fmt::format("aiming the corrected line of sight at Hz {} rad, V {} rad did not converge in {} "
                              "iterations",
                              hz_rad, v_rad, kMaxIterations)};
}

AimResult InstrumentModel::aim_point(const Eigen::Vector3d& p_instrument) const {
  if (!p_instrument.allFinite()) return AimError{"invalid_input", "the point to aim at is not finite"};
  if (!chain_) {
    if (p_instrument.norm() < geometry::IkOptions{}.min_target_distance_m) {
      return AimError{"target_at_origin", "the point to aim at is at the instrument's origin"};
    }
    const geometry::Polar polar = geometry::polar_from_xyz(p_instrument);
    return face_one_solution(polar.hz_rad, polar.v_rad, 0.0, 0);
  }
  const geometry::IkResult ik = geometry::ik_edm(*chain_, p_instrument);
  if (!ik.ok()) {
    return AimError{std::string(geometry::to_string(ik.status)),
                    fmt::format("no reading puts the corrected beam through the point (miss {} m after {} iterations)",
                                ik.residual_m, ik.iterations)};
  }
  return face_one_solution(ik.joints.phi_rad, ik.joints.theta_rad, ik.residual_m, ik.iterations);
}

}  // namespace tachy::core
