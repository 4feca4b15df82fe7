// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_support_plan.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

std::size_t default_support_count(CornerMethod method) {
  switch (method) {
    case CornerMethod::support_line: return kDefaultLineSupports;
    case CornerMethod::support_plane: return kDefaultPlaneSupports;
    case CornerMethod::robust_line: return kDefaultRobustLineSupports;
    case CornerMethod::robust_plane: return kDefaultRobustPlaneSupports;
    default: return 1;
  }
}

Direction offset_direction(const Direction& target, const CornerFace& face, double a_rad, double b_rad) {
  // sin V₀ turns an arc across the line of sight into an Hz step; it is
  // bounded away from 0 because corner targets are never at the zenith
  // (the caller validates V₀).
  const double sin_v = std::sin(target.v_rad);
  return Direction{target.hz_rad + face.hz_side * a_rad / sin_v, target.v_rad + face.v_side * b_rad};
}

std::array<Direction, 3> probe_directions(const CornerOptions& options) {
  const CornerFace face = options.face.value_or(CornerFace{});
  const double d = options.probe_offset_rad;
  return {offset_direction(options.target, face, d, d), offset_direction(options.target, face, 2 * d, d),
          offset_direction(options.target, face, d, 2 * d)};
}

std::array<Direction, 2> edge_directions(const CornerOptions& options) {
  const CornerFace face = options.face.value_or(CornerFace{});
  const double d = options.probe_offset_rad;
  return {offset_direction(options.target, face, 2 * d, -d), offset_direction(options.target, face, -d, 2 * d)};
}

Direction FaceModel::at(double x_a_m, double x_b_m) const {
  return offset_direction(target, face, x_a_m / metres_per_rad_a, x_b_m / metres_per_rad_b);
}

Eigen::Vector2d FaceModel::position_of(const Direction& d) const {
  const double a_rad = face.hz_side * geometry::angle_difference(d.hz_rad, target.hz_rad) * std::sin(target.v_rad);
  const double b_rad = face.v_side * (d.v_rad - target.v_rad);
  return {a_rad * metres_per_rad_a, b_rad * metres_per_rad_b};
}

std::optional<FaceModel> face_model_from_probes(const CornerOptions& options,
                                                const std::array<CornerObservation, 3>& probes) {
  std::array<Eigen::Vector3d, 3> p;
  for (std::size_t i = 0; i < 3; ++i) {
    p[i] = geometry::xyz_from_polar({probes[i].hz_rad, probes[i].v_rad, probes[i].distance_m});
  }
  const double delta = options.probe_offset_rad;
  FaceModel m;
  m.target = options.target;
  m.face = options.face.value_or(CornerFace{});
  m.distance_m = probes[0].distance_m;
  m.metres_per_rad_a = (p[1] - p[0]).norm() / delta;
  m.metres_per_rad_b = (p[2] - p[0]).norm() / delta;
  // A face seen almost edge-on stretches without bound; beyond 20× the
  // range per radian (incidence below 3°) the probes did not see one face.
  const double limit = 20.0 * m.distance_m;
  if (!(m.metres_per_rad_a > 0.0) || !(m.metres_per_rad_b > 0.0) || m.metres_per_rad_a > limit ||
      m.metres_per_rad_b > limit) {
    return std::nullopt;
  }
  m.footprint_radius_m = options.footprint.radius_m(m.distance_m);
  return m;
}

double plain_clearance_m(const CornerOptions& options, const FaceModel& face) {
  return options.plain_clearance_footprints * face.footprint_radius_m;
}

double robust_clearance_m(const CornerOptions& options, const FaceModel& face) {
  return options.robust_clearance_footprints * face.footprint_radius_m;
}

Eigen::Vector2d nearby_point(const CornerOptions& options, const FaceModel& face) {
  const double offset =
      options.nearby_offset_m > 0.0 ? options.nearby_offset_m : std::sqrt(2.0) * plain_clearance_m(options, face);
  const double each = offset / std::sqrt(2.0);
  return {each, each};
}

FacePoints plain_line_points(const CornerOptions& options, const FaceModel& face, std::size_t count) {
  const double c = plain_clearance_m(options, face);
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> along(c, std::max(c, options.roi_radius_m));
  std::vector<double> xs;
  for (std::size_t i = 0; i < count; ++i) xs.push_back(along(rng));
  std::sort(xs.begin(), xs.end());
  FacePoints out;
  for (const double x : xs) out.emplace_back(x, c);
  return out;
}

Eigen::Vector2d line_check_point(const CornerOptions& options, const FaceModel& face) {
  const double c = plain_clearance_m(options, face);
  const double stretch_a = std::max(1.0, face.metres_per_rad_a / face.distance_m);
  return {c * stretch_a, c};
}

FacePoints plain_plane_points(const CornerOptions& options, const FaceModel& face, std::size_t count) {
  const double c = plain_clearance_m(options, face);
  const double r_max = options.roi_radius_m;
  std::mt19937_64 rng(options.seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  FacePoints out;
  // Rejection sampling of the quarter disc minus the clearance strips; the
  // strips are a few mm of a 0.5 m region, so acceptance is near π/4 of tries.
  for (std::size_t tries = 0; out.size() < count && tries < 1000 * count + 1000; ++tries) {
    const double r = r_max * std::sqrt(unit(rng));
    const double phi = unit(rng) * std::numbers::pi / 2;
    const Eigen::Vector2d x(r * std::cos(phi), r * std::sin(phi));
    if (x.x() >= c && x.y() >= c) out.push_back(x);
  }
  return out;
}

namespace {

/// Golden-angle sunflower over the quarter annulus r_min..r_max: even
/// coverage, deterministic. Candidates within the clearance strips are
/// dropped, so more are laid out until `count` remain.
FacePoints sunflower(double r_min, double r_max, double clearance, std::size_t count) {
  const double golden = (3.0 - std::sqrt(5.0)) / 2.0;  // fraction of a turn
  for (std::size_t n = count; n < 20 * count + 20; ++n) {
    FacePoints out;
    for (std::size_t k = 0; k < n; ++k) {
      const double f = (static_cast<double>(k) + 0.5) / static_cast<double>(n);
      const double r = std::sqrt(r_min * r_min + f * (r_max * r_max - r_min * r_min));
      const double phi = std::fmod(static_cast<double>(k) * golden, 1.0) * std::numbers::pi / 2;
      const Eigen::Vector2d x(r * std::cos(phi), r * std::sin(phi));
      if (x.x() >= clearance && x.y() >= clearance) out.push_back(x);
    }
    if (out.size() >= count) {
      out.resize(count);
      return out;
    }
  }
  return {};
}

}  // namespace

FacePoints robust_plane_points(const CornerOptions& options, const FaceModel& face, std::size_t count) {
  return sunflower(0.0, options.neighbourhood_radius_m, robust_clearance_m(options, face), count);
}

FacePoints robust_plane_ring_points(const CornerOptions& options, const FaceModel& face, std::size_t count) {
  return sunflower(options.neighbourhood_radius_m, 2.0 * options.neighbourhood_radius_m,
                   robust_clearance_m(options, face), count);
}

FacePoints robust_profile_points(const CornerOptions& options, const FaceModel& face, double x_a_m) {
  const double c = robust_clearance_m(options, face);
  const double r_max = std::max(options.neighbourhood_radius_m, 2 * c);
  FacePoints out;
  for (std::size_t k = 0; k < kRobustProfileShots; ++k) {
    const double t = static_cast<double>(k) / static_cast<double>(kRobustProfileShots - 1);
    out.emplace_back(x_a_m, c + t * (r_max - c));
  }
  return out;
}

FacePoints robust_line_points(const CornerOptions& options, const FaceModel& face, double edge_distance_m,
                              std::size_t count) {
  const double c = robust_clearance_m(options, face);
  const double r_max = std::max(options.neighbourhood_radius_m, 2 * c);
  FacePoints out;
  for (std::size_t k = 0; k < count; ++k) {
    const double t = count > 1 ? static_cast<double>(k) / static_cast<double>(count - 1) : 0.0;
    out.emplace_back(c + t * (r_max - c), edge_distance_m);
  }
  return out;
}

}  // namespace tachy::core
