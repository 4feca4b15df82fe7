// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_estimate.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "tachy/geometry/line_fit.hpp"
#include "tachy/geometry/line_geometry.hpp"
#include "tachy/geometry/plane_fit.hpp"
#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

constexpr double kAngleStepRad = 1e-7;
constexpr double kDistanceStepM = 1e-6;

CornerFailure degenerate(std::string message) { return CornerFailure{"degenerate_geometry", std::move(message), {}}; }

geometry::Ray view_ray(const Direction& target) {
  return geometry::make_ray(Eigen::Vector3d::Zero(), geometry::direction_from_angles(target.hz_rad, target.v_rad));
}

Eigen::Vector3d xyz(const CornerObservation& o) { return geometry::xyz_from_polar({o.hz_rad, o.v_rad, o.distance_m}); }

}  // namespace

CornerModel corner_model(CornerMethod method) {
  switch (method) {
    case CornerMethod::direct:
    case CornerMethod::nearby: return CornerModel::measured_point;
    case CornerMethod::support_point: return CornerModel::support_point;
    case CornerMethod::support_line:
    case CornerMethod::robust_line: return CornerModel::line;
    case CornerMethod::support_plane:
    case CornerMethod::robust_plane: return CornerModel::plane;
  }
  return CornerModel::measured_point;
}

std::vector<Eigen::Vector3d> points_of(std::span<const CornerObservation> readings) {
  std::vector<Eigen::Vector3d> out;
  out.reserve(readings.size());
  for (const auto& r : readings) out.push_back(xyz(r));
  return out;
}

std::variant<Eigen::Vector3d, CornerFailure> evaluate_corner(CornerModel model, const Direction& target,
                                                             std::span<const CornerObservation> readings) {
  const std::size_t minimum = model == CornerModel::line ? 2 : model == CornerModel::plane ? 3 : 1;
  if (readings.size() < minimum) {
    return CornerFailure{"invalid_options",
                         fmt::format("this method needs at least {} support reading(s), got {}", minimum,
                                     readings.size()),
                         {}};
  }
  switch (model) {
    case CornerModel::measured_point: return xyz(readings[0]);
    case CornerModel::point_on_face: {
      if (readings.size() < 4) {
        return CornerFailure{"invalid_options", "the point on the face needs the shot and three probes", {}};
      }
      auto fit = geometry::fit_plane(points_of(readings.subspan(1)));
      if (!fit) return degenerate("probe plane: " + fit.error().message);
      geometry::Plane through_shot = fit->plane;
      through_shot.point = xyz(readings[0]);
      auto hit = geometry::intersect_ray_plane(view_ray(target), through_shot);
      if (!hit || hit->status != geometry::RayPlaneStatus::kHit) {
        return degenerate("nearby: the corner's view ray does not meet the face through the nearby point");
      }
      return hit->point;
    }
    case CornerModel::support_point:
      // Eqn. 5.2: x₁ ≈ G(φ₁, θ₁, d₂).
      return geometry::xyz_from_polar({target.hz_rad, target.v_rad, readings[0].distance_m});
    case CornerModel::line: {
      const auto points = points_of(readings);
      auto fit = geometry::fit_line(points);
      if (!fit) return degenerate("support line: " + fit.error().message);
      auto closest = geometry::closest_point_on_line_to_ray(view_ray(target), fit->line);
      if (!closest) return degenerate("support line: " + closest.error().message);
      if (closest->status == geometry::RayLineStatus::kParallel) {
        return degenerate("support line: the corner's view ray is parallel to the fitted line");
      }
      if (closest->status == geometry::RayLineStatus::kBehindOrigin) {
        return degenerate("support line: the fitted line's closest approach lies behind the instrument");
      }
      // The thesis intersects the two lines in the least-squares sense and
      // keeps the point on the view ray: the corner is where the user aimed.
      return closest->on_ray;
    }
    case CornerModel::plane: {
      const auto points = points_of(readings);
      auto fit = geometry::fit_plane(points);
      if (!fit) return degenerate("support plane: " + fit.error().message);
      auto hit = geometry::intersect_ray_plane(view_ray(target), fit->plane);
      if (!hit) return degenerate("support plane: " + hit.error().message);
      if (hit->status == geometry::RayPlaneStatus::kParallel) {
        return degenerate("support plane: the corner's view ray is parallel to the fitted plane (eqn. 5.11's "
                          "denominator is zero)");
      }
      if (hit->status == geometry::RayPlaneStatus::kBehindOrigin) {
        return degenerate("support plane: the view ray meets the fitted plane behind the instrument");
      }
      return hit->point;
    }
  }
  return degenerate("unknown corner model");
}

std::variant<CornerEstimate, CornerFailure> estimate_corner(CornerModel model, const Direction& target,
                                                            std::span<const CornerObservation> readings,
                                                            const SensorUncertainty& sensor,
                                                            double target_sigma_rad) {
  auto centre = evaluate_corner(model, target, readings);
  if (auto* failure = std::get_if<CornerFailure>(&centre)) return std::move(*failure);
  CornerEstimate out;
  out.point = std::get<Eigen::Vector3d>(centre);

  // Σ is diagonal: every reading's errors are independent (separate encoder
  // and EDM draws), so C = Σ_k (∂x/∂q_k)·σ_k²·(∂x/∂q_k)ᵀ.
  std::vector<CornerObservation> moved(readings.begin(), readings.end());
  Direction moved_target = target;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  const auto add_term = [&](double& quantity, double step, double sigma) -> std::optional<CornerFailure> {
    if (!(sigma > 0.0)) return std::nullopt;
    const double saved = quantity;
    quantity = saved + step;
    auto plus = evaluate_corner(model, moved_target, moved);
    quantity = saved - step;
    auto minus = evaluate_corner(model, moved_target, moved);
    quantity = saved;
    if (auto* f = std::get_if<CornerFailure>(&plus)) return *f;
    if (auto* f = std::get_if<CornerFailure>(&minus)) return *f;
    const Eigen::Vector3d derivative =
        (std::get<Eigen::Vector3d>(plus) - std::get<Eigen::Vector3d>(minus)) / (2.0 * step);
    covariance += (sigma * sigma) * derivative * derivative.transpose();
    return std::nullopt;
  };
  const bool uses_target = model != CornerModel::measured_point;
  if (uses_target) {
    if (auto f = add_term(moved_target.hz_rad, kAngleStepRad, target_sigma_rad)) return *f;
    if (auto f = add_term(moved_target.v_rad, kAngleStepRad, target_sigma_rad)) return *f;
  }
  for (auto& reading : moved) {
    // The support point method takes only the distance of its reading.
    if (model != CornerModel::support_point) {
      if (auto f = add_term(reading.hz_rad, kAngleStepRad, sensor.angle_sigma_rad)) return *f;
      if (auto f = add_term(reading.v_rad, kAngleStepRad, sensor.angle_sigma_rad)) return *f;
    }
    if (auto f = add_term(reading.distance_m, kDistanceStepM, sensor.distance_sigma_m(reading.distance_m))) return *f;
  }
  out.covariance = covariance;
  out.sigma_m = std::sqrt(std::max(0.0, covariance.trace()));

  if (model == CornerModel::line || model == CornerModel::plane) {
    const auto points = points_of(readings);
    if (model == CornerModel::line) {
      auto fit = geometry::fit_line(points);
      if (fit) out.residuals_m = fit->residuals_m, out.rms_residual_m = fit->rms_m;
    } else {
      auto fit = geometry::fit_plane(points);
      if (fit) out.residuals_m = fit->residuals_m, out.rms_residual_m = fit->rms_m;
    }
  }
  return out;
}

std::variant<Eigen::Vector3d, CornerFailure> support_point_bias(const Direction& target,
                                                                const CornerObservation& support,
                                                                std::span<const CornerObservation> probes) {
  auto at_target = evaluate_corner(CornerModel::plane, target, probes);
  if (auto* failure = std::get_if<CornerFailure>(&at_target)) return std::move(*failure);
  auto at_support = evaluate_corner(CornerModel::plane, Direction{support.hz_rad, support.v_rad}, probes);
  if (auto* failure = std::get_if<CornerFailure>(&at_support)) return std::move(*failure);
  const Eigen::Vector3d& t = std::get<Eigen::Vector3d>(at_target);
  const double range_difference_m = std::get<Eigen::Vector3d>(at_support).norm() - t.norm();
  return Eigen::Vector3d(range_difference_m * t.normalized());
}

void add_systematic(CornerEstimate& estimate, const Eigen::Vector3d& bias_m) {
  estimate.covariance += bias_m * bias_m.transpose();
  estimate.sigma_m = std::sqrt(std::max(0.0, estimate.covariance.trace()));
}

}  // namespace tachy::core
