// SPDX-License-Identifier: Apache-2.0
// The a-priori uncertainty of one shot and the EDM's beam footprint, for the
// jobs that state an uncertainty or test their residuals against it (corner
// measurement, registration). One place, so that every job uses the same
// figures: on the simulator the profile's own encoder σ and EDM u_a, u_p
// (times the EDM mode's noise factor, over the shots it averages); on any
// other instrument the nominal figures of the ms60-like profile (1″,
// 2 mm + 2 ppm), since the HAL reports no accuracy class yet.
#pragma once

#include "tachy/core/corner_method.hpp"
#include "tachy/hal/types.hpp"

namespace tachy::sim {
class SimInstrument;
}

namespace tachy::app {

core::SensorUncertainty shot_uncertainty(const sim::SimInstrument* simulator, hal::EdmMode mode);
core::BeamFootprint beam_footprint(const sim::SimInstrument* simulator);

}  // namespace tachy::app
