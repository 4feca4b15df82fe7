// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_check_shot.hpp"

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "tachy/geometry/spherical.hpp"

namespace tachy::core {

bool check_fit_at_corner(Integrity& integrity, CornerModel model, const std::optional<CornerObservation>& shot,
                         std::span<const CornerObservation> readings, const std::optional<FitQuality>& quality,
                         const SensorUncertainty& sensor, double alpha) {
  const std::string basis = fmt::format(
      "a shot on the support {} next to the corner, not in the fit, against the fit's prediction along its ray: "
      "two-sided normal test, false-alarm rate {:g}",
      model == CornerModel::plane ? "plane" : "line", alpha);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!shot) return integrity.check("fit_at_corner", nan, CheckBound::at_most, 0.0, "m", basis + " (no return)");
  const Direction ray{shot->hz_rad, shot->v_rad};
  auto predicted = estimate_corner(model, ray, readings, sensor, 0.0);
  auto* e = std::get_if<CornerEstimate>(&predicted);
  if (e == nullptr) {
    return integrity.check("fit_at_corner", nan, CheckBound::at_most, 0.0, "m",
                           basis + " (the fit gives no prediction there)");
  }
  // The prediction's uncertainty as the corner's is stated from the same fit.
  if (quality) apply_fit_quality(*e, *quality, ray);
  const Eigen::Vector3d r = geometry::direction_from_angles(ray.hz_rad, ray.v_rad);
  const double fit_sigma = std::sqrt(std::max(0.0, r.dot(e->covariance * r)));
  const double sigma =
      std::max(std::hypot(fit_sigma, sensor.distance_sigma_m(shot->distance_m)), kCornerPrecisionFloorM);
  return integrity.check("fit_at_corner", std::abs(shot->distance_m - e->point.dot(r)), CheckBound::at_most,
                         normal_two_sided_limit(alpha) * sigma, "m", basis);
}

}  // namespace tachy::core
