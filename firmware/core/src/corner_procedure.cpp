// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_procedure.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "tachy/core/corner_check_shot.hpp"
#include "tachy/core/corner_estimate.hpp"
#include "tachy/core/corner_flat_part.hpp"
#include "tachy/core/corner_integrity.hpp"
#include "tachy/geometry/line_fit.hpp"
#include "tachy/geometry/ransac.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

/// RANSAC inlier threshold: 3 σ_d (a point of pure EDM noise is rejected
/// with probability 0.3 %), at least 0.2 mm so that noise-free simulation
/// still groups points of one face despite rounding.
constexpr double kRansacSigmas = 3.0;
constexpr double kRansacFloorM = 0.2e-3;
/// A robust fit needs at least this fraction of its shots to agree; a fillet
/// leaves about 45 % of the neighbourhood flat, an uneven face one or two
/// triangles — both above it; scattered shots are not a surface.
constexpr double kMinConsensusFraction = 0.3;
/// robust_plane measures a second, wider scale when fewer than this share of
/// the neighbourhood's shots agree on one plane.
constexpr double kSecondScaleBelow = 0.9;

CornerFailure invalid(std::string field, std::string message) {
  return CornerFailure{"invalid_options", message, {{"field", std::move(field)}}};
}

bool finite_nonneg(double x) { return std::isfinite(x) && x >= 0.0; }
bool finite_pos(double x) { return std::isfinite(x) && x > 0.0; }

std::size_t minimum_supports(CornerMethod m) {
  switch (m) {
    case CornerMethod::support_line: return 2;
    case CornerMethod::support_plane: return 3;
    case CornerMethod::robust_line: return 3;
    case CornerMethod::robust_plane: return 4;
    default: return 1;
  }
}

}  // namespace

CornerProcedure::CornerProcedure(CornerOptions options) : options_(std::move(options)) {}

std::variant<CornerProcedure, CornerFailure> CornerProcedure::create(CornerOptions o) {
  const double v_margin = 0.01;
  if (!std::isfinite(o.target.hz_rad) || !std::isfinite(o.target.v_rad) || o.target.v_rad <= v_margin ||
      o.target.v_rad >= std::numbers::pi - v_margin) {
    return invalid("target", "target: Hz must be finite and V in (0.01, pi - 0.01) rad (not at the zenith or nadir)");
  }
  for (const auto& d : o.support) {
    if (!std::isfinite(d.hz_rad) || !std::isfinite(d.v_rad) || d.v_rad <= 0.0 || d.v_rad >= std::numbers::pi) {
      return invalid("support", "support: every direction needs a finite Hz and V in (0, pi) rad");
    }
  }
  if (o.support.size() > kMaxCornerSupports || o.support_count > kMaxCornerSupports) {
    return invalid("support_count", fmt::format("at most {} support shots", kMaxCornerSupports));
  }
  if (o.method == CornerMethod::direct && !o.support.empty()) {
    return invalid("support", "the direct method takes no support directions");
  }
  if (!o.support.empty() && o.support.size() < minimum_supports(o.method)) {
    return invalid("support", fmt::format("{} needs at least {} support directions, got {}", to_string(o.method),
                                          minimum_supports(o.method), o.support.size()));
  }
  if (o.support_count != 0 && o.support_count < minimum_supports(o.method)) {
    return invalid("support_count", fmt::format("{} needs at least {} support shots, got {}", to_string(o.method),
                                                minimum_supports(o.method), o.support_count));
  }
  if ((o.method == CornerMethod::direct || o.support.empty()) && !o.face) {
    return invalid("face",
                   o.method == CornerMethod::direct
                       ? "the direct method needs the visible face (lower_left, lower_right, upper_left, upper_right): "
                         "its probes there tell whether the beam at the corner hit the face alone"
                       : "automatic support directions need the visible face (lower_left, lower_right, upper_left, "
                         "upper_right) or explicit support directions");
  }
  if (o.face && (std::abs(o.face->hz_side) != 1 || std::abs(o.face->v_side) != 1)) {
    return invalid("face", "face sides must be -1 or +1");
  }
  if (!finite_nonneg(o.sensor.angle_sigma_rad) || !finite_nonneg(o.sensor.distance_ua_m) ||
      !finite_nonneg(o.sensor.distance_up) || !finite_nonneg(o.target_sigma_rad)) {
    return invalid("sensor", "uncertainties must be finite and >= 0");
  }
  if (!finite_nonneg(o.footprint.exit_radius_m) || !finite_nonneg(o.footprint.half_divergence_rad) ||
      o.footprint.half_divergence_rad >= 0.1) {
    return invalid("footprint", "beam footprint: exit radius >= 0, half divergence in [0, 0.1) rad");
  }
  if (!finite_nonneg(o.nearby_offset_m) || !finite_pos(o.roi_radius_m) || !finite_pos(o.neighbourhood_radius_m) ||
      !finite_nonneg(o.plain_clearance_footprints) || !finite_nonneg(o.robust_clearance_footprints)) {
    return invalid("options", "radii, offsets and clearances must be finite (radii > 0)");
  }
  if (!(o.false_alarm_rate > 0.0 && o.false_alarm_rate < 0.5)) {
    return invalid("false_alarm_rate", "the false-alarm rate must be in (0, 0.5)");
  }
  if (!(o.probe_offset_rad > 0.0 && o.probe_offset_rad <= 0.1)) {
    return invalid("probe_offset_rad", "probe offset must be in (0, 0.1] rad");
  }
  CornerProcedure p(std::move(o));
  p.plan_initial();
  return p;
}

void CornerProcedure::plan_initial() {
  const CornerMethod m = options_.method;
  support_count_ = options_.support_count != 0 ? options_.support_count : default_support_count(m);
  if (!options_.face) {
    // Explicit support without a face: no probes, so no face checks.
    queue_explicit_support();
    return;
  }
  // With a face, every method probes it first: the probes give the support
  // layout and the integrity checks (corner_integrity.hpp) their reference.
  phase_ = Phase::probes;
  for (const auto& d : probe_directions(options_)) queue_.push_back({d, CornerShotRole::probe});
  for (const auto& d : edge_directions(options_)) queue_.push_back({d, CornerShotRole::edge});
}

void CornerProcedure::queue_explicit_support() {
  phase_ = Phase::measuring;
  if (options_.method == CornerMethod::nearby || options_.method == CornerMethod::support_point) {
    queue_.push_back({options_.support.front(), CornerShotRole::nearby});
  } else {
    for (const auto& d : options_.support) queue_.push_back({d, CornerShotRole::support});
  }
}

CornerStep CornerProcedure::next() {
  if (final_) return *final_;
  if (queue_.empty()) advance();
  if (final_) return *final_;
  return queue_.front();
}

void CornerProcedure::feed(const std::optional<CornerObservation>& reading) {
  if (final_ || queue_.empty()) return;
  const CornerRequest request = queue_.front();
  queue_.pop_front();
  shots_.push_back(CornerShot{request.role, request.direction, reading});
  if (reading) return;
  // A miss on a shot the method cannot do without ends it; support and
  // profile shots are many, and the fit decides whether enough remain.
  if (request.role == CornerShotRole::target || request.role == CornerShotRole::nearby ||
      request.role == CornerShotRole::probe) {
    fail(CornerFailure{"no_target",
                       fmt::format("no EDM return at the {} direction (Hz {:.6f}, V {:.6f} rad){}",
                                   to_string(request.role), request.direction.hz_rad, request.direction.v_rad,
                                   request.role == CornerShotRole::probe ? ": is the face on the side given?" : ""),
                       {{"role", std::string(to_string(request.role))},
                        {"hz", request.direction.hz_rad},
                        {"v", request.direction.v_rad}}});
  }
}

std::size_t CornerProcedure::expected_shots() const {
  const CornerMethod m = options_.method;
  const bool single_shot = m == CornerMethod::direct || m == CornerMethod::nearby || m == CornerMethod::support_point;
  std::size_t later = 0;
  switch (phase_) {
    case Phase::probes:
      later = single_shot                                     ? 1
              : !options_.support.empty()                     ? options_.support.size()
              : options_.method == CornerMethod::robust_line  ? kRobustProfileShots + support_count_
              : options_.method == CornerMethod::support_line ? support_count_ + 1  // the check shot
                                                              : support_count_;
      break;
    case Phase::profile: later = support_count_; break;
    default: break;
  }
  return shots_.size() + queue_.size() + later;
}

void CornerProcedure::fail(CornerFailure failure) {
  queue_.clear();
  phase_ = Phase::done;
  final_ = std::move(failure);
}

void CornerProcedure::queue(const FacePoints& points, CornerShotRole role) {
  for (const auto& x : points) queue_.push_back({face_->at(x.x(), x.y()), role});
}

std::vector<std::size_t> CornerProcedure::successful(CornerShotRole role, std::size_t from) const {
  std::vector<std::size_t> out;
  for (std::size_t i = from; i < shots_.size(); ++i) {
    if (shots_[i].role == role && shots_[i].observation) out.push_back(i);
  }
  return out;
}

void CornerProcedure::advance() {
  switch (phase_) {
    case Phase::probes: plan_after_probes(); return;
    case Phase::profile: plan_line_after_profile(); return;
    case Phase::measuring:
    case Phase::line: finish(); return;
    case Phase::done: return;
  }
}

void CornerProcedure::plan_after_probes() {
  const auto probes = successful(CornerShotRole::probe);
  if (probes.size() != 3) {
    fail(CornerFailure{"no_target", "a probe shot found no target", {}});
    return;
  }
  face_ = face_model_from_probes(options_, {*shots_[probes[0]].observation, *shots_[probes[1]].observation,
                                            *shots_[probes[2]].observation});
  if (!face_) {
    fail(CornerFailure{"degenerate_geometry",
                       "the three probe shots do not lie on one face in front of the instrument (coincident or "
                       "seen edge-on)",
                       {}});
    return;
  }
  if (!options_.support.empty()) {
    queue_explicit_support();
    return;
  }
  phase_ = Phase::measuring;
  switch (options_.method) {
    case CornerMethod::direct: queue_.push_back({options_.target, CornerShotRole::target}); break;
    case CornerMethod::nearby:
    case CornerMethod::support_point: queue({nearby_point(options_, *face_)}, CornerShotRole::nearby); break;
    case CornerMethod::support_line:
      queue(plain_line_points(options_, *face_, support_count_), CornerShotRole::support);
      // After the supports, so that it changes none of their readings.
      queue({line_check_point(options_, *face_)}, CornerShotRole::check);
      break;
    case CornerMethod::support_plane:
      queue(plain_plane_points(options_, *face_, support_count_), CornerShotRole::support);
      break;
    case CornerMethod::robust_plane:
      queue(robust_plane_points(options_, *face_, support_count_), CornerShotRole::support);
      break;
    case CornerMethod::robust_line:
      phase_ = Phase::profile;
      profile_x_a_m_ = robust_clearance_m(options_, *face_);
      profile_start_ = shots_.size();
      queue(robust_profile_points(options_, *face_, profile_x_a_m_), CornerShotRole::profile);
      break;
  }
}

void CornerProcedure::plan_line_after_profile() {
  // The profile was laid out at robust_profile_points(); the successful shots
  // keep that order (ascending distance from the horizontal edge).
  const FacePoints layout = robust_profile_points(options_, *face_, profile_x_a_m_);
  std::vector<std::size_t> shot_of_layout;
  std::vector<CornerObservation> readings;
  std::size_t k = 0;
  for (std::size_t i = profile_start_; i < shots_.size(); ++i) {
    const auto& s = shots_[i];
    if (s.role != CornerShotRole::profile) continue;
    if (s.observation) {
      shot_of_layout.push_back(k);
      readings.push_back(*s.observation);
    }
    ++k;
  }
  if (readings.size() < 3) {
    // Seen obliquely, a rounded vertical edge hides the face next to it
    // (its silhouette lies inside the face): move the profile further in.
    const double further = 3.0 * profile_x_a_m_;
    if (further <= options_.neighbourhood_radius_m) {
      profile_x_a_m_ = further;
      profile_start_ = shots_.size();
      queue(robust_profile_points(options_, *face_, profile_x_a_m_), CornerShotRole::profile);
      return;
    }
    fail(CornerFailure{"no_target",
                       fmt::format("only {} of {} profile shots across the edge found the face", readings.size(),
                                   layout.size()),
                       {}});
    return;
  }
  const double sigma_d = options_.sensor.distance_sigma_m(face_->distance_m);
  const auto points = points_of(readings);
  geometry::RansacOptions ro;
  ro.inlier_threshold_m = std::max(kRansacSigmas * sigma_d, kRansacFloorM);
  ro.seed = options_.seed;
  auto ransac = geometry::ransac_line(points, ro);
  if (!ransac) {
    fail(CornerFailure{"surface_not_planar", "the profile across the edge is not straight anywhere: " +
                                                 ransac.error().message,
                       {}});
    return;
  }
  const auto& line = ransac->fit.line;
  // The straight part of the face starts where the residuals of the profile's
  // line stay within the two-sided normal limit at the false-alarm rate (floor
  // as RANSAC's): a tighter band stops the walk on noise alone and sends the
  // line far from the edge, where the face's tilt across it moves the corner.
  const double walk_limit = std::max(normal_two_sided_limit(options_.false_alarm_rate) * sigma_d, kRansacFloorM);
  // From the farthest inlier towards the edge: the straight part ends at the
  // first point off the line (a fillet's curve, a chamfer, a broken edge).
  std::size_t far = ransac->inliers.back();
  std::size_t first_straight = far;
  for (std::size_t i = far + 1; i-- > 0;) {
    if (line.distance_m(points[i]) > walk_limit) break;
    first_straight = i;
  }
  // Where the walk stopped before the profile's first shot (a shot nearer the
  // edge left the line, or found no surface), the edge is not sharp, and the
  // first point the walk accepts is only one whose departure fell below the
  // walk's limit: a rounded or chamfered edge leaves the face gradually, so
  // that point may still lie up to that limit behind it, and the line along the
  // edge would run there. The line keeps one more profile step clear.
  profile_straight_to_edge_ = shot_of_layout[first_straight] == 0;
  if (shot_of_layout[first_straight] > 0 && first_straight + 2 <= far) ++first_straight;
  profile_straight_.clear();
  for (std::size_t i = first_straight; i <= far; ++i) {
    if (line.distance_m(points[i]) <= walk_limit) profile_straight_.push_back(readings[i]);
  }
  const double edge_distance =
      std::max(layout[shot_of_layout[first_straight]].y(), robust_clearance_m(options_, *face_));
  phase_ = Phase::line;
  queue(robust_line_points(options_, *face_, edge_distance, support_count_), CornerShotRole::support);
}

std::vector<std::size_t> CornerProcedure::consensus(const std::vector<std::size_t>& shots) const {
  if (shots.size() < 2) return {};
  std::vector<CornerObservation> all;
  for (const auto i : shots) all.push_back(*shots_[i].observation);
  const double range = face_ ? face_->distance_m : all.front().distance_m;
  geometry::RansacOptions ro;
  ro.inlier_threshold_m = std::max(kRansacSigmas * options_.sensor.distance_sigma_m(range), kRansacFloorM);
  ro.seed = options_.seed;
  const auto points = points_of(all);
  std::vector<std::size_t> inliers;
  if (corner_model(options_.method) == CornerModel::plane) {
    if (points.size() < 3) return {};
    auto r = geometry::ransac_plane(points, ro);
    if (r) inliers = r->inliers;
  } else {
    auto r = geometry::ransac_line(points, ro);
    if (r) inliers = r->inliers;
  }
  std::vector<std::size_t> out;
  for (const auto j : inliers) out.push_back(shots[j]);
  return out;
}

std::size_t CornerProcedure::support_shots_before(std::size_t end) const {
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(end, shots_.size()); ++i) n += shots_[i].role == CornerShotRole::support;
  return n;
}

double CornerProcedure::edge_distance_of(std::size_t i) const {
  const Eigen::Vector2d x = face_->position_of(shots_[i].aimed);
  return std::min(x.x(), x.y());
}

std::vector<std::size_t> CornerProcedure::flat_part(const std::vector<std::size_t>& shots) const {
  std::vector<Eigen::Vector3d> points;
  std::vector<double> edge_distance, sigma;
  for (const auto i : shots) {
    const auto& o = *shots_[i].observation;
    points.push_back(points_of(std::span(&o, 1)).front());
    edge_distance.push_back(edge_distance_of(i));
    sigma.push_back(options_.sensor.distance_sigma_m(o.distance_m));
  }
  std::vector<std::size_t> out;
  for (const auto k : flat_part_of_face(points, edge_distance, sigma, minimum_supports(options_.method))) {
    out.push_back(shots[k]);
  }
  return out;
}

void CornerProcedure::finish() {
  const CornerMethod m = options_.method;
  const CornerModel model = corner_model(m);
  std::vector<std::size_t> used;
  switch (m) {
    case CornerMethod::direct: used = successful(CornerShotRole::target); break;
    case CornerMethod::nearby:
    case CornerMethod::support_point: used = successful(CornerShotRole::nearby); break;
    default: used = successful(CornerShotRole::support); break;
  }
  const std::size_t minimum = minimum_supports(m);
  if (used.size() < minimum) {
    fail(CornerFailure{"no_target",
                       fmt::format("{}: only {} support shot(s) found the face, {} needed", to_string(m), used.size(),
                                   minimum),
                       {}});
    return;
  }
  std::vector<std::size_t> outliers;
  if (is_robust_method(m)) {
    std::vector<std::size_t> inliers = consensus(used);
    if (m == CornerMethod::robust_plane) {
      // Share of the support shots aimed before shot `end` that agree. A shot
      // that found no surface did not agree: seen obliquely, a rounded edge
      // hides the face next to it, and the few shots left there fit a plane
      // tilted along the curve all too well.
      const auto fraction = [this](const std::vector<std::size_t>& in, std::size_t end) {
        const std::size_t aimed = support_shots_before(end);
        return aimed == 0 ? 0.0 : static_cast<double>(in.size()) / static_cast<double>(aimed);
      };
      if (!ring_start_ && options_.support.empty() && fraction(inliers, shots_.size()) < kSecondScaleBelow) {
        // No dominant plane next to the corner: look at twice the radius too.
        ring_start_ = shots_.size();
        queue(robust_plane_ring_points(options_, *face_, support_count_), CornerShotRole::support);
        return;
      }
      if (ring_start_) {
        // The scale whose largest plane explains the larger share of its
        // shots wins: an uneven face has its corner's own facet near it, a
        // fillet its flat part farther out.
        std::vector<std::size_t> inner;
        for (const auto i : used) {
          if (i < *ring_start_) inner.push_back(i);
        }
        const auto inner_inliers = consensus(inner);
        if (fraction(inner_inliers, *ring_start_) > fraction(inliers, shots_.size())) {
          for (const auto i : used) {
            if (i >= *ring_start_) outliers.push_back(i);
          }
          used = std::move(inner);
          inliers = inner_inliers;
        }
      }
    }
    const auto needed = std::max<std::size_t>(
        minimum, static_cast<std::size_t>(std::ceil(kMinConsensusFraction * static_cast<double>(used.size()))));
    if (inliers.size() < needed) {
      fail(CornerFailure{"surface_not_planar",
                         fmt::format("{}: no {} agrees with at least {} of the {} support shots (largest consensus {})",
                                     to_string(m), model == CornerModel::plane ? "plane" : "line", needed,
                                     used.size(), inliers.size()),
                         {{"consensus", inliers.size()}, {"needed", needed}}});
      return;
    }
    if (m == CornerMethod::robust_plane && face_) inliers = flat_part(inliers);
    for (const auto i : used) {
      if (!std::binary_search(inliers.begin(), inliers.end(), i)) outliers.push_back(i);
    }
    std::sort(outliers.begin(), outliers.end());
    used = std::move(inliers);
  }

  std::vector<CornerObservation> readings;
  for (const auto i : used) readings.push_back(*shots_[i].observation);
  std::vector<CornerObservation> probes;
  if (face_) {
    for (const auto i : successful(CornerShotRole::probe)) probes.push_back(*shots_[i].observation);
  }
  const bool point_method = model == CornerModel::measured_point || model == CornerModel::support_point;
  // nearby after probes: the nearby point moved back to the corner along the
  // face (corner_estimate.hpp, point_on_face).
  const bool corrected = m == CornerMethod::nearby && probes.size() == 3;
  std::vector<CornerObservation> inputs = readings;
  if (corrected) inputs.insert(inputs.end(), probes.begin(), probes.end());
  auto estimate = estimate_corner(corrected ? CornerModel::point_on_face : model, options_.target, inputs,
                                  options_.sensor, options_.target_sigma_rad);
  if (auto* failure = std::get_if<CornerFailure>(&estimate)) {
    fail(std::move(*failure));
    return;
  }
  auto& e = std::get<CornerEstimate>(estimate);
  if (m == CornerMethod::support_point && probes.size() == 3) {
    // The probes saw the face's incidence, so eqn. 5.2's range difference is
    // known; the thesis' method leaves it uncorrected, the uncertainty states
    // it. (With explicit support directions there are no probes, and the
    // covariance holds the sensor terms only.)
    const auto bias = support_point_bias(options_.target, readings.front(), probes);
    if (const auto* b = std::get_if<Eigen::Vector3d>(&bias)) add_systematic(e, *b);
  }

  Integrity integrity;
  const double alpha = options_.false_alarm_rate;
  if (probes.size() == 3) {
    std::array<std::optional<CornerObservation>, 2> across;
    std::size_t k = 0;
    for (const auto& shot : shots_) {
      if (shot.role == CornerShotRole::edge && k < across.size()) across[k++] = shot.observation;
    }
    check_face_edges(integrity, across, probes, options_.sensor, alpha);
    if (point_method) {
      check_shot_on_face(integrity, m == CornerMethod::direct ? "target" : "nearby", readings.front(), probes,
                         options_.sensor, alpha);
    }
  }
  const auto quality = fit_quality(model, options_.target, readings, options_.sensor);
  if (quality) {
    if (options_.planarity_check) check_fit(integrity, *quality, alpha);
    apply_fit_quality(e, *quality, options_.target);
  }
  for (const auto& shot : shots_) {
    // The plain line's shot next to the corner (corner_check_shot.hpp).
    if (shot.role == CornerShotRole::check) {
      check_fit_at_corner(integrity, model, shot.observation, readings, quality, options_.sensor, alpha);
    }
  }
  if (m == CornerMethod::robust_line && profile_straight_.size() >= 2) {
    // The face's tilt across the edge, seen by the profile, as a Type B term
    // (corner_integrity.hpp, cross_slope_shift).
    if (const auto shift = cross_slope_shift(options_.target, readings, profile_straight_, e.point)) {
      add_systematic(e, *shift);
    }
  }
  if (m == CornerMethod::robust_line && face_ && profile_straight_.size() >= 2) {
    // Both lines extrapolated to the point of the edge where the profile
    // crosses it: on one plane they meet there.
    const Direction crossing = face_->at(profile_x_a_m_, 0.0);
    auto along = estimate_corner(CornerModel::line, crossing, readings, options_.sensor, 0.0);
    auto across = estimate_corner(CornerModel::line, crossing, profile_straight_, options_.sensor, 0.0);
    const auto* a = std::get_if<CornerEstimate>(&along);
    const auto* b = std::get_if<CornerEstimate>(&across);
    if (a != nullptr && b != nullptr) check_profile_agreement(integrity, crossing, *a, *b, alpha);
  }
  if (!point_method && face_) {
    std::vector<double> edge_distance;
    // The line methods' lines run along the horizontal edge: along them, only
    // the distance from the vertical edge changes (corner_support_plan.hpp).
    for (const auto i : used) {
      edge_distance.push_back(model == CornerModel::line ? face_->position_of(shots_[i].aimed).x()
                                                         : edge_distance_of(i));
    }
    if (const auto shift = rounded_edge_shift(model, options_.target, readings, edge_distance, options_.sensor)) {
      add_systematic(e, *shift);
    }
  }
  if (!point_method && probes.size() == 3) {
    check_corner_not_behind_face(integrity, options_.target, e, probes, options_.sensor, alpha);
    check_probes_not_in_front(integrity, model, readings, probes, options_.sensor, alpha);
    // What the probes see of the model next to the corner, as a Type B
    // term (corner_integrity.hpp, probe_offset_shift); after the checks, so
    // that corner_behind_face does not judge the corner with a sigma grown by
    // the very offset it tests.
    if (const auto offset =
            probe_offset(model, readings, probes, options_.sensor, quality ? quality->variance_factor : 1.0)) {
      // The robust methods count probes behind the model as expected where
      // an edge may be rounded; robust_line's profile shows whether it is:
      // straight up to its first shot, the edge is sharp, and probes behind
      // the line are relief between it and the corner, as for the plain fits.
      const bool rounded_possible =
          m == CornerMethod::robust_plane || (m == CornerMethod::robust_line && !profile_straight_to_edge_);
      add_systematic(e, probe_offset_shift(*offset, options_.target,
                                           rounded_possible ? ProbeOffsetSide::in_front
                                                            : ProbeOffsetSide::significant_either,
                                           alpha));
    }
  }

  CornerResult result;
  result.method = m;
  result.point = e.point;
  result.uncorrected_point = corrected ? points_of(std::span(readings.data(), 1)).front() : e.point;
  result.covariance = e.covariance;
  result.sigma_m = e.sigma_m;
  result.residuals_m = std::move(e.residuals_m);
  result.support_indices = used;
  result.outlier_indices = std::move(outliers);
  double sum = 0.0;
  for (const auto& r : readings) sum += (points_of(std::span(&r, 1)).front() - e.point).norm();
  result.support_distance_m = readings.empty() ? 0.0 : sum / static_cast<double>(readings.size());
  result.shots = shots_;
  result.integrity = std::move(integrity);
  if (!result.integrity.good()) {
    const Integrity verdict = result.integrity;
    fail(integrity_failure(verdict, m, std::make_shared<const CornerResult>(std::move(result))));
    return;
  }
  phase_ = Phase::done;
  final_ = std::move(result);
}

}  // namespace tachy::core
