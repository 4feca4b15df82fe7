// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_procedure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tachy/core/scan_paths.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

nlohmann::json xyz(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

nlohmann::json frame_json(const CornerFrame& f) {
  return {{"origin", xyz(f.origin)},
          {"x_axis", xyz(f.axes.col(0))},
          {"y_axis", xyz(f.axes.col(1))},
          {"z_axis", xyz(f.axes.col(2))}};
}

/// Each corner plane's inliers that are farther than `exclusion_m` from the
/// other two planes.
std::array<std::vector<Eigen::Vector3d>, 3> corner_fit_points(const MeasuredCorner& corner,
                                                             const std::vector<Eigen::Vector3d>& points,
                                                             double exclusion_m) {
  std::array<std::vector<Eigen::Vector3d>, 3> out;
  for (std::size_t k = 0; k < 3; ++k) {
    for (const auto i : corner.planes[k].inliers) {
      bool near_edge = false;
      for (std::size_t j = 0; j < 3; ++j) {
        near_edge = near_edge || (j != k && std::abs(corner.planes[j].plane.signed_distance_m(points[i])) < exclusion_m);
      }
      if (!near_edge) out[k].push_back(points[i]);
    }
  }
  return out;
}

}  // namespace

RegistrationResult<CornerRegistrationProcedure> CornerRegistrationProcedure::create(std::shared_ptr<const CadModel> cad,
                                                            const CadCornerSelection& selection,
                                                            const Direction& centre,
                                                            const CornerRegistrationOptions& options) {
  if (!cad) return RegistrationError{"no_cad_model", "no CAD model is loaded (cad.load or cad.upload first)"};
  if (!(options.edge_exclusion_m >= 0.0) || !std::isfinite(options.edge_exclusion_m)) {
    return RegistrationError{"invalid_params", "edge_exclusion_m must be finite and >= 0"};
  }
  if (options.points < 9 || options.points > 1000) {
    return RegistrationError{"invalid_params",
                             fmt::format("points must be in [9, 1000] (three planes of three), got {}", options.points)};
  }
  auto path = circle_scan_path(centre, options.radius_rad, options.points);
  if (const auto* e = std::get_if<PathError>(&path)) {
    return RegistrationError{"invalid_params", fmt::format("{}: {}", e->field, e->message)};
  }
  auto corner = select_cad_corner(*cad, selection, options.cad_corner);
  if (auto* e = std::get_if<RegistrationError>(&corner)) return std::move(*e);
  CornerRegistrationProcedure p;
  p.cad_ = std::move(cad);
  p.cad_corner_ = std::get<CadCorner>(corner);
  p.options_ = options;
  p.path_ = std::move(std::get<std::vector<Direction>>(path));
  p.centre_ = centre;
  return p;
}

std::optional<Direction> CornerRegistrationProcedure::next() const {
  if (shots_.size() >= path_.size()) return std::nullopt;
  return path_[shots_.size()];
}

void CornerRegistrationProcedure::record(const std::optional<MeasuredPoint>& shot) {
  if (shots_.size() < path_.size()) shots_.push_back(shot);
}

RegistrationResult<CornerRegistration> CornerRegistrationProcedure::finish() const {
  std::vector<Eigen::Vector3d> points;
  for (const auto& s : shots_) {
    if (s) points.push_back(s->p_instrument);
  }
  CornerEstimationOptions estimation = options_.estimation;
  if (!estimation.aim) {
    // The user aimed at the corner: it lies inside the scanned circle.
    estimation.aim = geometry::direction_from_angles(centre_.hz_rad, centre_.v_rad);
    estimation.max_aim_angle_rad = options_.radius_rad;
  }
  auto measured = estimate_corner(points, path_.size(), estimation);
  if (auto* e = std::get_if<RegistrationError>(&measured)) {
    e->data["measured_points"] = points.size();
    e->data["missed_points"] = shots_.size() - points.size();
    return std::move(*e);
  }
  CornerRegistration out;
  out.measured = std::move(std::get<MeasuredCorner>(measured));
  out.cad = cad_corner_;
  out.frame_pose = pose_from_corners(out.measured.frame, out.cad.frame, options_.dof);
  out.pose = out.frame_pose;
  out.fit_points = corner_fit_points(out.measured, points, options_.edge_exclusion_m);
  if (options_.corner_icp) out.pose = refine_pose_on_corner(out.frame_pose, out.cad, out.fit_points);
  out.measured_points = points.size();
  out.missed_points = shots_.size() - points.size();
  out.integrity = corner_registration_integrity(*cad_, out.cad, out.pose, out.fit_points, points, options_.integrity);
  return out;
}

RegistrationResult<RefineProcedure> RefineProcedure::create(std::shared_ptr<const CadModel> cad,
                                                            const Eigen::Isometry3d& T_coarse, const Direction& start,
                                                            const hal::ServoModel& servo,
                                                            const RefineProcedureOptions& options) {
  if (!cad) return RegistrationError{"no_cad_model", "no CAD model is loaded (cad.load or cad.upload first)"};
  auto plan = plan_refinement_samples(*cad, T_coarse, start, servo, options.sampling);
  if (auto* e = std::get_if<RegistrationError>(&plan)) return std::move(*e);
  RefineProcedure p;
  p.cad_ = std::move(cad);
  p.T_coarse_ = T_coarse;
  p.options_ = options;
  p.plan_ = std::move(std::get<SamplePlan>(plan));
  p.queue_ = p.plan_.targets;
  p.spares_ = p.plan_.spares;
  return p;
}

std::optional<Direction> RefineProcedure::next() const {
  if (done_ >= queue_.size()) return std::nullopt;
  return queue_[done_].direction;
}

void RefineProcedure::record(const std::optional<MeasuredPoint>& shot) {
  if (done_ >= queue_.size()) return;
  const SampleTarget target = queue_[done_];
  ++done_;
  if (shot) {
    points_.push_back(shot->p_instrument);
    point_targets_.push_back(target);
    return;
  }
  ++missed_;
  if (replacements_ >= options_.max_replacements || spares_.empty()) return;
  // A replacement on the same polygon if one is left, else any spare.
  auto it = std::find_if(spares_.begin(), spares_.end(), [&](const SampleTarget& s) { return s.polygon == target.polygon; });
  if (it == spares_.end()) it = spares_.begin();
  queue_.push_back(*it);
  spares_.erase(it);
  ++replacements_;
}

RegistrationResult<RefineRegistration> RefineProcedure::finish() const {
  auto icp = refine_icp(*cad_, points_, T_coarse_, options_.icp);
  if (auto* e = std::get_if<RegistrationError>(&icp)) {
    e->data["measured"] = points_.size();
    e->data["missed"] = missed_;
    return std::move(*e);
  }
  RefineRegistration out;
  out.icp = std::move(std::get<IcpResult>(icp));
  out.T_initial = T_coarse_;
  out.measured_targets = point_targets_;
  out.planned = plan_.targets.size();
  out.missed = missed_;
  out.replacements = replacements_;
  out.visible_polygons = plan_.visible_polygons.size();
  out.candidates = plan_.candidate_count;
  out.planned_slew_s = plan_.planned_slew_s;
  out.given_order_slew_s = plan_.given_order_slew_s;
  out.integrity = refine_integrity(*cad_, out.icp, options_.integrity);
  return out;
}

nlohmann::json corner_registration_json(const CornerRegistration& r) {
  nlohmann::json planes = nlohmann::json::array();
  for (const auto& p : r.measured.planes) {
    planes.push_back({{"normal", xyz(p.plane.normal)}, {"point", xyz(p.plane.point)}, {"inliers", p.inliers.size()}});
  }
  return {{"pose", pose_json(r.pose.T_cad_instrument)},
          {"dof", std::string(to_string(r.pose.dof))},
          {"corner_fit_rms_m", r.pose.rms_m},
          {"frame_match_pose", pose_json(r.frame_pose.T_cad_instrument)},
          {"measured_corner", frame_json(r.measured.frame)},
          {"measured_planes", std::move(planes)},
          {"cad_corner", frame_json(r.cad.frame)},
          {"cad_polygons", r.cad.polygons},
          {"votes_positive", r.measured.votes_positive},
          {"votes_negative", r.measured.votes_negative},
          {"measured_points", r.measured_points},
          {"missed_points", r.missed_points},
          {"diagnostics", corner_diagnostics_json(r.measured.diagnostics)},
          {"integrity", integrity_json(r.integrity)}};
}

nlohmann::json refine_registration_json(const RefineRegistration& r) {
  nlohmann::json samples = nlohmann::json::array();
  for (std::size_t i = 0; i < r.icp.samples.size(); ++i) {
    const auto& s = r.icp.samples[i];
    nlohmann::json item = {{"point", xyz(s.p_instrument)},
                           {"point_cad", xyz(s.p_cad)},
                           {"residual_m", s.residual_m},
                           {"weight", s.weight},
                           {"rejected", s.rejected}};
    if (i < r.measured_targets.size()) {
      item["polygon"] = r.measured_targets[i].polygon;
      item["target_cad"] = xyz(r.measured_targets[i].p_cad);
    }
    samples.push_back(std::move(item));
  }
  const auto change = pose_error(r.T_initial, r.icp.T_cad_instrument);
  return {{"pose", pose_json(r.icp.T_cad_instrument)},
          {"dof", std::string(to_string(r.icp.dof))},
          {"uncertainty", covariance_json(r.icp)},
          {"rms_m", r.icp.rms_m},
          {"rejected", r.icp.rejected},
          {"iterations", r.icp.iterations},
          {"converged", r.icp.converged},
          {"last_step_sigmas", r.icp.last_step_sigmas},
          {"robust_scale_m", r.icp.scale_m},
          {"change_from_initial", {{"translation_m", change.translation_m}, {"rotation_rad", change.rotation_rad}}},
          {"planned", r.planned},
          {"missed", r.missed},
          {"replacements", r.replacements},
          {"visible_polygons", r.visible_polygons},
          {"candidates", r.candidates},
          {"planned_slew_s", r.planned_slew_s},
          {"given_order_slew_s", r.given_order_slew_s},
          {"samples", std::move(samples)},
          {"integrity", integrity_json(r.integrity)}};
}

}  // namespace tachy::core
