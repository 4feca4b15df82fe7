// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/point_transfer.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::geometry {

Eigen::Vector3d base_from_tool(const DhModel& model, Tool tool, const JointAngles& q,
                               const Eigen::Vector3d& p_tool) {
  return tool_pose(model, tool, q) * p_tool;
}

Eigen::Vector3d tool_from_base(const DhModel& model, Tool tool, const JointAngles& q,
                               const Eigen::Vector3d& p_base) {
  const Eigen::Isometry3d T = tool_pose(model, tool, q);
  // Rᵀ(p − t) rather than T⁻¹·p: subtract first, for site coordinates.
  return T.linear().transpose() * (p_base - T.translation());
}

std::optional<PixelProjection> project_to_image(const DhModel& model, const CameraModel& camera,
                                                const JointAngles& q, const Eigen::Vector3d& p_base) {
  return camera.project(tool_from_base(model, Tool::kCamera, q, p_base));
}

double edm_beam_distance(const DhModel& model, const JointAngles& q, const Eigen::Vector3d& p_base) {
  return tool_from_base(model, Tool::kEdm, q, p_base).z();
}

Eigen::Vector2d edm_beam_offset(const DhModel& model, const JointAngles& q, const Eigen::Vector3d& p_base) {
  return tool_from_base(model, Tool::kEdm, q, p_base).head<2>();
}

Eigen::Vector3d point_from_pixel(const DhModel& model, const CameraModel& camera, const JointAngles& q,
                                 const Eigen::Vector2d& pixel_px, double ray_length_m) {
  return back_project(camera, tool_pose(model, Tool::kCamera, q), pixel_px).at(ray_length_m);
}

Eigen::Vector3d point_from_distance(const DhModel& model, const JointAngles& q, double distance_m) {
  return tool_pose(model, Tool::kEdm, q) * Eigen::Vector3d(0.0, 0.0, distance_m);
}

std::string_view to_string(IkStatus status) {
  switch (status) {
    case IkStatus::kConverged:
      return "converged";
    case IkStatus::kTargetAtOrigin:
      return "target_at_origin";
    case IkStatus::kUnreachable:
      return "unreachable";
    case IkStatus::kNoConvergence:
      return "no_convergence";
    case IkStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

IkResult ik_edm_spherical(const Eigen::Vector3d& p_base, Face face, double min_target_distance_m) {
  IkResult out;
  if (!p_base.allFinite() || !std::isfinite(min_target_distance_m) || min_target_distance_m < 0.0) {
    out.status = IkStatus::kInvalidInput;
    return out;
  }
  Polar polar = polar_from_xyz(p_base);  // eqn. 4.8
  out.distance_m = polar.distance_m;
  if (!(polar.distance_m >= min_target_distance_m) || polar.distance_m == 0.0) {
    out.status = IkStatus::kTargetAtOrigin;
    return out;
  }
  if (face == Face::kTwo) polar = to_other_face(polar);
  // Face II of the zenith reads V = 2π; report it as the equal angle 0.
  out.joints = {wrap_two_pi(polar.hz_rad), wrap_two_pi(polar.v_rad)};
  out.residual_m = (xyz_from_polar(polar) - p_base).norm();
  out.status = IkStatus::kConverged;
  return out;
}

namespace {

/// A ray fixed in a tool frame, through the tool origin, with an orthonormal
/// basis (e1, e2) of the plane normal to it; the residual of the solver is
/// the target's offset from the ray in that basis.
struct ToolRay {
  Tool tool = Tool::kEdm;
  Eigen::Vector3d direction;
  Eigen::Vector3d e1;
  Eigen::Vector3d e2;
};

ToolRay make_tool_ray(Tool tool, const Eigen::Vector3d& direction_tool) {
  ToolRay ray;
  ray.tool = tool;
  ray.direction = direction_tool.normalized();
  ray.e1 = ray.direction.unitOrthogonal();
  ray.e2 = ray.direction.cross(ray.e1);
  return ray;
}

struct RayEvaluation {
  Eigen::Vector2d offset_m;    ///< target offset from the ray, (e1, e2)
  double along_m = 0.0;        ///< target position along the ray
  double from_origin_m = 0.0;  ///< target distance from the ray origin
  Eigen::Matrix2d jacobian;    ///< ∂offset/∂(φ, θ), m/rad
};

RayEvaluation evaluate(const DhModel& model, const ToolRay& ray, const JointAngles& q,
                       const Eigen::Vector3d& p_base, bool with_jacobian) {
  const ChainPoses fk = forward_kinematics(model, q);
  const Eigen::Isometry3d& T = ray.tool == Tool::kEdm ? fk.T_base_edm : fk.T_base_cam;
  const Eigen::Matrix3d R_tool_base = T.linear().transpose();
  const Eigen::Vector3d p_tool = R_tool_base * (p_base - T.translation());
  RayEvaluation out;
  out.offset_m = {ray.e1.dot(p_tool), ray.e2.dot(p_tool)};
  out.along_m = ray.direction.dot(p_tool);
  out.from_origin_m = p_tool.norm();
  if (with_jacobian) {
    // Turning joint i by dq rotates everything distal about the joint axis
    // (origin o_i, unit axis z_i, base frame); the fixed target then moves in
    // the tool frame by −Rᵀ(z_i × (p − o_i))·dq.
    const Eigen::Isometry3d* joint_frames[2] = {&fk.T_base_frame1, &fk.T_base_frame2};
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector3d axis = joint_frames[i]->linear().col(2);
      const Eigen::Vector3d lever = p_base - joint_frames[i]->translation();
      const Eigen::Vector3d dp_tool = -(R_tool_base * axis.cross(lever));
      out.jacobian.col(i) = Eigen::Vector2d(ray.e1.dot(dp_tool), ray.e2.dot(dp_tool));
    }
  }
  return out;
}

/// Coarse seed: the grid point of the requested face whose ray direction is
/// closest to the direction of the target (largest cosine). 24 × 12 cells of
/// 15°, well inside the basin of convergence of any near-spherical chain.
JointAngles grid_seed(const DhModel& model, const ToolRay& ray, const Eigen::Vector3d& p_base, Face face) {
  constexpr int kPhiSteps = 24;
  constexpr int kThetaSteps = 12;
  const double theta_start = face == Face::kOne ? 0.0 : kPi;
  JointAngles best;
  double best_cosine = -2.0;
  for (int i = 0; i < kPhiSteps; ++i) {
    for (int j = 0; j < kThetaSteps; ++j) {
      const JointAngles q{kTwoPi * i / kPhiSteps, theta_start + kPi * (j + 0.5) / kThetaSteps};
      const RayEvaluation e = evaluate(model, ray, q, p_base, false);
      const double cosine = e.from_origin_m > 0.0 ? e.along_m / e.from_origin_m : -1.0;
      if (cosine > best_cosine) {
        best_cosine = cosine;
        best = q;
      }
    }
  }
  return best;
}

/// Default seed: the spherical model's closed-form answer (eqn. 4.8) when its
/// ray already points within the grid's resolution of the target — true for
/// any near-spherical instrument and ~50× cheaper than the grid — else the grid.
JointAngles default_seed(const DhModel& model, const ToolRay& ray, const Eigen::Vector3d& p_base, Face face) {
  const double kAcceptCosine = std::cos(kPi / 12);  // 15°, one grid cell
  Polar polar = polar_from_xyz(p_base);
  if (face == Face::kTwo) polar = to_other_face(polar);
  const JointAngles spherical{polar.hz_rad, polar.v_rad};
  const RayEvaluation e = evaluate(model, ray, spherical, p_base, false);
  if (e.from_origin_m > 0.0 && e.along_m >= kAcceptCosine * e.from_origin_m) return spherical;
  return grid_seed(model, ray, p_base, face);
}

/// θ in [0, π] for face I, (π, 2π) for face II; θ already wrapped to [0, 2π).
bool in_face(const JointAngles& q, Face face) { return (q.theta_rad <= kPi) == (face == Face::kOne); }

bool options_valid(const IkOptions& o) {
  const bool guess_ok = !o.initial_guess || (std::isfinite(o.initial_guess->phi_rad) &&
                                             std::isfinite(o.initial_guess->theta_rad));
  return guess_ok && o.max_iterations >= 0 && std::isfinite(o.residual_tolerance_m) &&
         o.residual_tolerance_m > 0.0 && std::isfinite(o.min_target_distance_m) &&
         o.min_target_distance_m >= 0.0;
}

/// Levenberg–Marquardt on the 2-vector offset(φ, θ). Each accepted step costs
/// one Jacobian; rejected steps raise the damping λ. The loop ends on
/// convergence, on the iteration cap, or when no step can lower the miss
/// distance any more (stationary point with a nonzero residual).
IkResult solve_from(const DhModel& model, const ToolRay& ray, const Eigen::Vector3d& p_base,
                    const IkOptions& options, JointAngles q) {
  // Damping bounds: below kLambdaMin LM is plain Gauss–Newton (quadratic
  // convergence); above kLambdaMax steps are ~1e-10 of a gradient step and
  // the minimum has been found.
  constexpr double kLambdaMin = 1e-15;
  constexpr double kLambdaMax = 1e10;
  // Stationary point with r ≠ 0: |Jᵀr| / (|J|·|r|) is the sine of the angle
  // between r and the range of J; it stays O(1) on the way to a true
  // solution (quadratic convergence) and falls linearly towards a miss.
  constexpr double kStationary = 1e-9;
  // An accepted step that shortens the miss by less than this fraction is no
  // progress: double rounding, or the floor of a nonzero minimum.
  constexpr double kNoProgress = 1e-12;

  IkResult out;
  RayEvaluation e = evaluate(model, ray, q, p_base, true);
  double cost = e.offset_m.squaredNorm();
  double lambda = 1e-3;
  bool stalled = false;
  while (true) {
    out.residual_m = std::sqrt(cost);
    if (e.from_origin_m < options.min_target_distance_m) {
      out.status = IkStatus::kTargetAtOrigin;
      return out;
    }
    if (out.residual_m <= options.residual_tolerance_m) break;
    const Eigen::Matrix2d A = e.jacobian.transpose() * e.jacobian;
    const Eigen::Vector2d g = e.jacobian.transpose() * e.offset_m;
    if (g.norm() <= kStationary * e.jacobian.norm() * out.residual_m) stalled = true;
    if (stalled || out.iterations >= options.max_iterations) break;
    // Marquardt scaling by diag(A), floored so that a joint with no effect
    // (the target on the standing axis makes φ irrelevant) is still damped.
    const double floor = 1e-12 * A.trace() + 1e-300;
    const Eigen::Matrix2d D = A.diagonal().cwiseMax(floor).asDiagonal();
    bool accepted = false;
    while (!accepted && lambda <= kLambdaMax) {
      const Eigen::Vector2d step = (A + lambda * D).ldlt().solve(-g);
      const JointAngles candidate{q.phi_rad + step.x(), q.theta_rad + step.y()};
      const RayEvaluation trial = evaluate(model, ray, candidate, p_base, true);
      const double trial_cost = trial.offset_m.squaredNorm();
      if (step.allFinite() && trial_cost < cost) {
        q = candidate;
        e = trial;
        cost = trial_cost;
        lambda = std::max(lambda * 0.1, kLambdaMin);
        accepted = true;
      } else {
        lambda *= 10.0;
      }
    }
    ++out.iterations;
    if (!accepted) {
      stalled = true;
      break;
    }
    if (std::sqrt(cost) > (1.0 - kNoProgress) * out.residual_m) stalled = true;
  }
  out.joints = {wrap_two_pi(q.phi_rad), wrap_two_pi(q.theta_rad)};
  out.distance_m = e.along_m;
  if (out.residual_m <= options.residual_tolerance_m) {
    // A ray also "passes through" a target behind its origin; that is not a
    // solution, and the caller retries from another seed.
    out.status = e.along_m > 0.0 ? IkStatus::kConverged : IkStatus::kUnreachable;
  } else {
    out.status = stalled ? IkStatus::kUnreachable : IkStatus::kNoConvergence;
  }
  return out;
}

IkResult solve_ray_ik(const DhModel& model, const ToolRay& ray, const Eigen::Vector3d& p_base,
                      const IkOptions& options) {
  if (!p_base.allFinite() || !ray.direction.allFinite() || !options_valid(options)) {
    return IkResult{};  // kInvalidInput
  }
  const JointAngles seed =
      options.initial_guess ? *options.initial_guess : default_seed(model, ray, p_base, options.face);
  IkResult result = solve_from(model, ray, p_base, options, seed);
  const bool behind = result.residual_m <= options.residual_tolerance_m && result.distance_m <= 0.0;
  if (behind && options.initial_guess) {
    // The caller's guess led to the ray pointing away from the target.
    IkResult retry = solve_from(model, ray, p_base, options, default_seed(model, ray, p_base, options.face));
    retry.iterations += result.iterations;
    result = retry;
  }
  if (result.ok() && !in_face(result.joints, options.face)) {
    // Near the zenith a step can carry θ through 0 into the other face. The
    // requested face's solution sits at the transit of this one, (φ + π, −θ),
    // exactly for the spherical model and within the model's offsets
    // otherwise; keep the first answer if the chain has none there.
    const JointAngles transit{result.joints.phi_rad + kPi, -result.joints.theta_rad};
    IkResult retry = solve_from(model, ray, p_base, options, transit);
    retry.iterations += result.iterations;
    if (retry.ok() && in_face(retry.joints, options.face)) return retry;
  }
  return result;
}

}  // namespace

IkResult ik_edm(const DhModel& model, const Eigen::Vector3d& p_base, const IkOptions& options) {
  return solve_ray_ik(model, make_tool_ray(Tool::kEdm, Eigen::Vector3d::UnitZ()), p_base, options);
}

IkResult ik_camera(const DhModel& model, const CameraModel& camera, const Eigen::Vector3d& p_base,
                   const Eigen::Vector2d& pixel_px, const IkOptions& options) {
  if (!pixel_px.allFinite()) return IkResult{};
  return solve_ray_ik(model, make_tool_ray(Tool::kCamera, camera.ray_direction_cam(pixel_px)), p_base,
                      options);
}

}  // namespace tachy::geometry
