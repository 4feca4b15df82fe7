// SPDX-License-Identifier: Apache-2.0
// The check shot of the plain support line: one more reading on the line,
// next to the corner, that the fit does not use. The plain line's supports
// lie anywhere between one clearance and the ROI along the horizontal edge
// (corner_support_plan.hpp), so between the nearest of them and the corner
// the face may bend (a facet's edge, relief) where no support reading sees it,
// and the line extrapolated to the corner misses it. Its residuals and the
// probes (20–40 mm inside the face, off the line across the edge, where the
// face's tilt across the edge dominates) do not show that; a reading on the
// line itself, as near the vertical edge as the beam footprint allows, does.
//
//  - fit_at_corner (surface_not_planar): the check shot's range against the
//    fitted line's prediction along the shot's own ray (the ray's closest
//    approach to the line, as for the corner), two-sided at the false-alarm
//    rate α: |d − t_fit| ≤ z·sqrt(σ_fit² + σ_d²), σ_fit the fit's covariance
//    along that ray as the corner's is stated (scaled by max(1, σ₀²/σ²), with
//    the relief term; corner_integrity.hpp, apply_fit_quality), σ_d the shot's
//    EDM σ. No return fails (value null): the face the line claims is not
//    there next to the corner.
//
// Frames and units as corner_method.hpp: instrument frame, metres, radians.
#pragma once

#include <optional>
#include <span>

#include "tachy/core/corner_estimate.hpp"
#include "tachy/core/corner_integrity.hpp"
#include "tachy/core/corner_method.hpp"
#include "tachy/core/integrity.hpp"

namespace tachy::core {

/// Adds fit_at_corner to `integrity` and returns whether it passed. `model`
/// is the fit's (line or plane), `readings` the fit's, `quality` its
/// fit_quality (nullopt: the a-priori covariance unscaled); `shot` nullopt
/// when the check shot found no target.
bool check_fit_at_corner(Integrity& integrity, CornerModel model, const std::optional<CornerObservation>& shot,
                         std::span<const CornerObservation> readings, const std::optional<FitQuality>& quality,
                         const SensorUncertainty& sensor, double alpha);

}  // namespace tachy::core
