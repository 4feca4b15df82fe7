// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_integrity.hpp"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tachy/geometry/line_fit.hpp"
#include "tachy/geometry/line_geometry.hpp"
#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/plane_fit.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

Eigen::Vector3d unit_ray(const Direction& d) { return geometry::direction_from_angles(d.hz_rad, d.v_rad); }

double floored(double sigma_m) { return std::max(sigma_m, kCornerPrecisionFloorM); }

std::string alpha_text(double alpha) { return fmt::format("false-alarm rate {:g}", alpha); }

}  // namespace

double normal_two_sided_limit(double alpha) { return std::sqrt(chi_square_upper_quantile(alpha, 1.0)); }

double normal_one_sided_limit(double alpha) { return std::sqrt(chi_square_upper_quantile(2.0 * alpha, 1.0)); }

std::optional<FaceRange> face_range(const Direction& direction, std::span<const CornerObservation> probes,
                                    const SensorUncertainty& sensor) {
  auto estimate = estimate_corner(CornerModel::plane, direction, probes, sensor, 0.0);
  const auto* e = std::get_if<CornerEstimate>(&estimate);
  if (e == nullptr) return std::nullopt;
  const Eigen::Vector3d r = unit_ray(direction);
  return FaceRange{e->point.dot(r), std::sqrt(std::max(0.0, r.dot(e->covariance * r)))};
}

bool check_shot_on_face(Integrity& integrity, std::string_view role, const CornerObservation& shot,
                        std::span<const CornerObservation> probes, const SensorUncertainty& sensor, double alpha) {
  const std::string name = "depth_step_" + std::string(role);
  const std::string basis = fmt::format(
      "the {} shot's range against the plane of the probes inside the face: two-sided normal test, {}", role,
      alpha_text(alpha));
  const auto face = face_range({shot.hz_rad, shot.v_rad}, probes, sensor);
  if (!face) {
    return integrity.check(name, std::numeric_limits<double>::quiet_NaN(), CheckBound::at_most, 0.0, "m",
                           basis + " (the probes span no plane)");
  }
  const double sigma = floored(std::hypot(sensor.distance_sigma_m(shot.distance_m), face->sigma_m));
  return integrity.check(name, std::abs(shot.distance_m - face->range_m), CheckBound::at_most,
                         normal_two_sided_limit(alpha) * sigma, "m", basis);
}

void check_face_edges(Integrity& integrity, const std::array<std::optional<CornerObservation>, 2>& across,
                      std::span<const CornerObservation> probes, const SensorUncertainty& sensor, double alpha) {
  constexpr std::array<const char*, 2> kNames{"edge_h", "edge_v"};
  constexpr std::array<const char*, 2> kEdges{"horizontal", "vertical"};
  for (std::size_t k = 0; k < across.size(); ++k) {
    const std::string basis = fmt::format(
        "a shot just across the corner's {} edge must leave the face's plane (a face that continues there has no "
        "corner): two-sided normal test, {}; no return passes (value null)",
        kEdges[k], alpha_text(alpha));
    if (!across[k]) {
      integrity.check(kNames[k], std::numeric_limits<double>::infinity(), CheckBound::at_least, 0.0, "m", basis);
      continue;
    }
    const auto& o = *across[k];
    const auto face = face_range({o.hz_rad, o.v_rad}, probes, sensor);
    if (!face) {
      integrity.check(kNames[k], std::numeric_limits<double>::quiet_NaN(), CheckBound::at_least, 0.0, "m",
                      basis + " (the probes span no plane)");
      continue;
    }
    const double sigma = floored(std::hypot(sensor.distance_sigma_m(o.distance_m), face->sigma_m));
    integrity.check(kNames[k], std::abs(o.distance_m - face->range_m), CheckBound::at_least,
                    normal_two_sided_limit(alpha) * sigma, "m", basis);
  }
}

std::optional<FitQuality> fit_quality(CornerModel model, const Direction& target,
                                      std::span<const CornerObservation> readings, const SensorUncertainty& sensor) {
  if (model != CornerModel::line && model != CornerModel::plane) return std::nullopt;
  const auto points = points_of(readings);
  const Eigen::Vector3d target_ray = unit_ray(target);
  std::vector<double> residuals;
  // The unit vector the residuals are measured along: the plane's normal, or
  // the line's direction (residuals perpendicular to it).
  Eigen::Vector3d axis;
  if (model == CornerModel::plane) {
    auto fit = geometry::fit_plane(points);
    if (!fit) return std::nullopt;
    residuals = fit->residuals_m;
    axis = fit->plane.normal;
  } else {
    auto fit = geometry::fit_line(points);
    if (!fit) return std::nullopt;
    residuals = fit->residuals_m;
    axis = fit->line.direction;
  }
  const double parameters = model == CornerModel::plane ? 3.0 : 2.0;
  FitQuality q;
  q.redundancy = static_cast<double>(readings.size()) - parameters;
  if (q.redundancy < 1.0) return std::nullopt;
  double sum_sq = 0.0;
  double noise_variance = 0.0;
  for (std::size_t i = 0; i < readings.size(); ++i) {
    const double c = axis.dot(points[i].normalized());
    const double sd = sensor.distance_sigma_m(readings[i].distance_m);
    const double sa = readings[i].distance_m * sensor.angle_sigma_rad;
    // Plane: the range noise along the normal, the angle noise across it.
    // Line: the range noise perpendicular to the line, both angle components.
    const double variance = model == CornerModel::plane ? sd * sd * c * c + sa * sa * (1.0 - c * c)
                                                        : sd * sd * (1.0 - c * c) + sa * sa * (1.0 + c * c);
    const double s = floored(std::sqrt(std::max(0.0, variance)));
    q.weighted_sum += residuals[i] * residuals[i] / (s * s);
    sum_sq += residuals[i] * residuals[i];
    noise_variance += s * s;
  }
  q.variance_factor = q.weighted_sum / q.redundancy;
  q.relief_variance_m2 =
      std::max(0.0, sum_sq / q.redundancy - noise_variance / static_cast<double>(readings.size()));
  const double c = std::abs(axis.dot(target_ray));
  const double geometric = model == CornerModel::plane ? c : std::sqrt(std::max(0.0, 1.0 - c * c));
  q.range_per_offset = 1.0 / std::max(geometric, 1e-3);
  return q;
}

bool check_fit(Integrity& integrity, const FitQuality& quality, double alpha) {
  return integrity.check("sigma0_ratio", std::sqrt(quality.variance_factor), CheckBound::at_most,
                         sigma0_ratio_limit(alpha, quality.redundancy), "",
                         fmt::format("variance factor test of the fit: r sigma0^2 / sigma^2 ~ chi2(r), r = {:g}, {}",
                                     quality.redundancy, alpha_text(alpha)));
}

void apply_fit_quality(CornerEstimate& estimate, const FitQuality& quality, const Direction& target) {
  estimate.covariance *= std::max(1.0, quality.variance_factor);
  const Eigen::Vector3d r = unit_ray(target);
  const double relief_range = std::sqrt(quality.relief_variance_m2) * quality.range_per_offset;
  add_systematic(estimate, relief_range * r);
}

bool check_corner_not_behind_face(Integrity& integrity, const Direction& target, const CornerEstimate& estimate,
                                  std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                                  double alpha) {
  const std::string basis = fmt::format(
      "the corner along its view ray against the plane of the probes next to it: a rounded or worn edge only "
      "removes material, so the corner may lie in front of that plane, not behind it; one-sided normal test, {}",
      alpha_text(alpha));
  const auto face = face_range(target, probes, sensor);
  if (!face) {
    return integrity.check("corner_behind_face", std::numeric_limits<double>::quiet_NaN(), CheckBound::at_most, 0.0,
                           "m", basis + " (the probes span no plane)");
  }
  const Eigen::Vector3d r = unit_ray(target);
  const double fit_sigma = std::sqrt(std::max(0.0, r.dot(estimate.covariance * r)));
  const double sigma = floored(std::hypot(fit_sigma, face->sigma_m));
  return integrity.check("corner_behind_face", estimate.point.dot(r) - face->range_m, CheckBound::at_most,
                         normal_one_sided_limit(alpha) * sigma, "m", basis);
}

bool check_probes_not_in_front(Integrity& integrity, CornerModel model, std::span<const CornerObservation> readings,
                               std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                               double alpha) {
  const std::string basis = fmt::format(
      "each probe's range against the fitted {} along the probe's ray: a rounded or worn edge only removes material, "
      "so a probe may lie behind the model, not in front of it; largest standardized excess of the {} probes, "
      "one-sided normal test, {} shared among them",
      model == CornerModel::plane ? "plane" : "line", probes.size(), alpha_text(alpha));
  double worst = -std::numeric_limits<double>::infinity();
  for (const auto& probe : probes) {
    const Direction ray{probe.hz_rad, probe.v_rad};
    auto estimate = estimate_corner(model, ray, readings, sensor, 0.0);
    const auto* e = std::get_if<CornerEstimate>(&estimate);
    if (e == nullptr) {
      worst = std::numeric_limits<double>::quiet_NaN();
      break;
    }
    const Eigen::Vector3d r = unit_ray(ray);
    const double model_sigma = std::sqrt(std::max(0.0, r.dot(e->covariance * r)));
    const double sigma = floored(std::hypot(model_sigma, sensor.distance_sigma_m(probe.distance_m)));
    worst = std::max(worst, (e->point.dot(r) - probe.distance_m) / sigma);
  }
  if (probes.empty()) worst = std::numeric_limits<double>::quiet_NaN();
  const double shared = alpha / static_cast<double>(std::max<std::size_t>(probes.size(), 1));
  return integrity.check("probes_not_in_front", worst, CheckBound::at_most, normal_one_sided_limit(shared), "",
                         basis);
}

bool check_profile_agreement(Integrity& integrity, const Direction& crossing, const CornerEstimate& line,
                             const CornerEstimate& profile, double alpha) {
  const Eigen::Vector3d r = unit_ray(crossing);
  const double variance = r.dot(line.covariance * r) + r.dot(profile.covariance * r);
  const double sigma = floored(std::sqrt(std::max(0.0, variance)));
  return integrity.check(
      "profile_agreement", std::abs(line.point.dot(r) - profile.point.dot(r)), CheckBound::at_most,
      normal_two_sided_limit(alpha) * sigma, "m",
      fmt::format("the line along the edge against the straight part of the profile across it, both extrapolated to "
                  "where the profile crosses the edge: two-sided normal test, {}",
                  alpha_text(alpha)));
}

std::optional<Eigen::Vector3d> rounded_edge_shift(CornerModel model, const Direction& target,
                                                  std::span<const CornerObservation> readings,
                                                  std::span<const double> edge_distance_m,
                                                  const SensorUncertainty& sensor) {
  if ((model != CornerModel::line && model != CornerModel::plane) || edge_distance_m.size() != readings.size()) {
    return std::nullopt;
  }
  const auto points = points_of(readings);
  const bool plane = model == CornerModel::plane;
  const Eigen::Vector3d r = unit_ray(target);
  // Depth axis pointing away from the station, the in-surface coordinates,
  // and where the corner lies in them (plane: the ray's intersection; line:
  // the ray's closest approach, as estimate_corner takes it).
  Eigen::Vector3d axis;
  Eigen::Vector3d centroid;
  Eigen::Matrix<double, 3, 2> in_surface = Eigen::Matrix<double, 3, 2>::Zero();
  Eigen::Vector2d corner = Eigen::Vector2d::Zero();
  if (plane) {
    auto fit = geometry::fit_plane(points);
    if (!fit) return std::nullopt;
    centroid = fit->plane.point;
    axis = fit->plane.normal.dot(centroid) < 0.0 ? Eigen::Vector3d(-fit->plane.normal) : fit->plane.normal;
    in_surface = fit->basis.leftCols<2>();
    corner = in_surface.transpose() * ((axis.dot(centroid) / axis.dot(r)) * r - centroid);
  } else {
    auto fit = geometry::fit_line(points);
    if (!fit) return std::nullopt;
    centroid = fit->line.point;
    const Eigen::Vector3d l = fit->line.direction;
    const double k = r.dot(l);
    axis = r - k * l;
    if (!(axis.norm() > 1e-6)) return std::nullopt;
    axis.normalize();
    in_surface.col(0) = l;
    corner.x() = (k * r.dot(centroid) - l.dot(centroid)) / (1.0 - k * k);
  }
  const Eigen::Index columns = plane ? 4 : 3;
  const Eigen::Index n = static_cast<Eigen::Index>(readings.size());
  if (n < columns + 1) return std::nullopt;
  double mean_e = 0.0;
  for (const double e : edge_distance_m) mean_e += e / static_cast<double>(n);
  Eigen::MatrixXd design(n, columns);
  Eigen::VectorXd depth(n), weight(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    const Eigen::Vector3d d = points[k] - centroid;
    design(i, 0) = 1.0;
    design(i, 1) = in_surface.col(0).dot(d);
    if (plane) design(i, 2) = in_surface.col(1).dot(d);
    design(i, columns - 1) = std::max(0.0, mean_e - edge_distance_m[k]);
    depth(i) = axis.dot(d);
    // As fit_quality's plane: range noise along the axis, angle noise across it.
    const double c = axis.dot(points[k].normalized());
    const double sd = sensor.distance_sigma_m(readings[k].distance_m);
    const double sa = readings[k].distance_m * sensor.angle_sigma_rad;
    const double s = floored(std::sqrt(std::max(0.0, sd * sd * c * c + sa * sa * (1.0 - c * c))));
    weight(i) = 1.0 / (s * s);
  }
  const Eigen::MatrixXd normal = design.transpose() * weight.asDiagonal() * design;
  // Scale-free rank test: the bend column must not be (nearly) a combination
  // of the others (readings at one edge distance: a zero column).
  const Eigen::VectorXd scale = normal.diagonal().cwiseSqrt();
  if (!(scale.minCoeff() > 0.0)) return std::nullopt;
  const Eigen::MatrixXd correlation = scale.asDiagonal().inverse() * normal * scale.asDiagonal().inverse();
  if (!(correlation.ldlt().vectorD().minCoeff() > 1e-9)) return std::nullopt;
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(normal);
  const Eigen::VectorXd solution = lu.solve(design.transpose() * weight.asDiagonal() * depth);
  const Eigen::VectorXd residual = depth - design * solution;
  const double variance_factor = residual.dot(weight.asDiagonal() * residual) / static_cast<double>(n - columns);
  // The flat part's depth at the corner, relative to the plain fit (whose
  // depth is 0 there by construction), and its variance.
  Eigen::VectorXd g = Eigen::VectorXd::Zero(columns);
  g(0) = 1.0;
  g(1) = corner.x();
  if (plane) g(2) = corner.y();
  const double delta = g.dot(solution);
  const double delta_variance = g.dot(lu.solve(g)) * std::max(1.0, variance_factor);
  // A rounded edge puts the flat part in front of the plain fit (delta < 0);
  // behind it is noise or relief. The squared bias less the estimate's own
  // variance is the unbiased estimate of the squared shift.
  if (!(delta < 0.0)) return Eigen::Vector3d::Zero();
  const double bias = std::sqrt(std::max(0.0, delta * delta - delta_variance));
  return Eigen::Vector3d((-bias / axis.dot(r)) * r);
}

std::optional<ProbeOffset> probe_offset(CornerModel model, std::span<const CornerObservation> readings,
                                        std::span<const CornerObservation> probes, const SensorUncertainty& sensor,
                                        double variance_factor) {
  if ((model != CornerModel::line && model != CornerModel::plane) || probes.empty()) return std::nullopt;
  const double n = static_cast<double>(probes.size());
  double mean = 0.0;
  double noise_variance = 0.0;
  double model_sigma = 0.0;
  for (const auto& probe : probes) {
    const Direction ray{probe.hz_rad, probe.v_rad};
    auto estimate = estimate_corner(model, ray, readings, sensor, 0.0);
    const auto* e = std::get_if<CornerEstimate>(&estimate);
    if (e == nullptr) return std::nullopt;
    const Eigen::Vector3d r = unit_ray(ray);
    mean += (e->point.dot(r) - probe.distance_m) / n;
    const double sd = sensor.distance_sigma_m(probe.distance_m);
    noise_variance += sd * sd / (n * n);
    model_sigma += std::sqrt(std::max(0.0, r.dot(e->covariance * r))) / n;
  }
  const double variance = noise_variance + std::max(1.0, variance_factor) * model_sigma * model_sigma;
  return ProbeOffset{mean, floored(std::sqrt(variance))};
}

Eigen::Vector3d probe_offset_shift(const ProbeOffset& offset, const Direction& target, ProbeOffsetSide side,
                                   double alpha) {
  const bool counted = side == ProbeOffsetSide::in_front
                           ? offset.mean_m > 0.0
                           : std::abs(offset.mean_m) > normal_two_sided_limit(alpha) * offset.sigma_m;
  if (!counted) return Eigen::Vector3d::Zero();
  const double shift = std::sqrt(std::max(0.0, offset.mean_m * offset.mean_m - offset.sigma_m * offset.sigma_m));
  // ē > 0: the probes lie in front of the model, towards the station.
  return Eigen::Vector3d((offset.mean_m > 0.0 ? -shift : shift) * unit_ray(target));
}

std::optional<Eigen::Vector3d> cross_slope_shift(const Direction& target, std::span<const CornerObservation> line,
                                                 std::span<const CornerObservation> profile,
                                                 const Eigen::Vector3d& line_corner) {
  auto along = geometry::fit_line(points_of(line));
  auto across = geometry::fit_line(points_of(profile));
  if (!along || !across) return std::nullopt;
  const Eigen::Vector3d normal = along->line.direction.cross(across->line.direction);
  if (!(normal.norm() > 1e-6)) return std::nullopt;
  const geometry::Plane face{normal.normalized(), along->line.point};
  auto hit = geometry::intersect_ray_plane(geometry::make_ray(Eigen::Vector3d::Zero(), unit_ray(target)), face);
  if (!hit || hit->status != geometry::RayPlaneStatus::kHit) return std::nullopt;
  return Eigen::Vector3d(hit->point - line_corner);
}

CornerFailure integrity_failure(const Integrity& integrity, CornerMethod method,
                                std::shared_ptr<const CornerResult> withheld) {
  const auto failures = integrity.failures();
  const auto first_with = [&](std::string_view prefix) -> const IntegrityCheck* {
    for (const auto* c : failures) {
      if (c->name.starts_with(prefix)) return c;
    }
    return nullptr;
  };
  std::string code = "integrity_failed";
  std::string advice = "measure the corner again";
  const bool plane_method = is_plane_method(method);
  if (first_with("edge_")) {
    code = "face_mismatch";
    advice =
        "the surface given as the face continues across the corner's edge, so the target is no corner of it: give "
        "the face the corner belongs to (--face: the quadrant where the corner's own surface lies), or aim at the "
        "corner again";
  } else if (const auto* c = first_with("depth_step_")) {
    code = "mixed_target";
    advice = fmt::format(
        "the {} shot does not lie on the face next to it: the beam is split between surfaces at different depths "
        "or the edge is rounded; take the corner from the face with support_plane or robust_plane (robust_line for "
        "an edge), or aim further inside the face",
        c->name.substr(std::string_view("depth_step_").size()));
  } else if (first_with("sigma0_ratio")) {
    code = "surface_not_planar";
    advice = plane_method || method == CornerMethod::support_line
                 ? std::string("the support points do not lie on one ") + (plane_method ? "plane" : "line") +
                       " within the instrument's noise: use the robust variant (robust_plane, robust_line), a "
                       "smaller roi_radius_m, or support directions on one flat part"
                 : "the support points do not fit the model within the instrument's noise: measure on a flatter part "
                   "or with more support shots";
  } else if (first_with("profile_agreement")) {
    code = "surface_not_planar";
    advice =
        "the line along the edge and the profile across it give different corners: the face next to the corner is "
        "not one plane (facets, a rounded edge); use robust_plane, or support directions on one flat part";
  } else if (first_with("corner_behind_face") || first_with("probes_not_in_front")) {
    code = "face_mismatch";
    advice = std::string(
                 "the fitted support surface lies behind the face next to the corner (support along a rounded edge, "
                 "on a facet tilting across the edge, or on another surface): use ") +
             (method == CornerMethod::robust_line    ? "robust_plane"
              : method == CornerMethod::robust_plane ? "a smaller neighbourhood_radius_m"
                                                     : "robust_line or robust_plane") +
             ", or support directions on the corner's own flat face";
  } else if (first_with("fit_at_corner")) {
    code = "surface_not_planar";
    advice =
        "a shot on the support line next to the corner does not lie on the fitted line: the face bends between the "
        "support shots and the corner (facets, relief) where no support reading sees it; use robust_line or "
        "robust_plane, whose support lies next to the corner, a smaller roi_radius_m, or aim at the corner again";
  }
  nlohmann::json failed = nlohmann::json::array();
  for (const auto* c : failures) failed.push_back(c->name);
  CornerFailure out{code,
                    fmt::format("{}: the corner failed its integrity checks ({})", to_string(method),
                                failure_summary(integrity)),
                    {{"integrity", integrity_json(integrity)}, {"failed", std::move(failed)}, {"advice", advice}},
                    std::move(withheld)};
  return out;
}

}  // namespace tachy::core
