// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/shot_uncertainty.hpp"

#include <algorithm>
#include <cmath>

#include "tachy/sim/instrument_profile.hpp"
#include "tachy/sim/sim_instrument.hpp"

namespace tachy::app {
namespace {

sim::InstrumentProfile uncertainty_profile(const sim::SimInstrument* simulator) {
  return simulator != nullptr ? simulator->profile() : sim::builtin_profile("ms60-like");
}

}  // namespace

core::SensorUncertainty shot_uncertainty(const sim::SimInstrument* simulator, hal::EdmMode mode) {
  const auto p = uncertainty_profile(simulator);
  const double factor = p.edm.mode(mode).noise_factor / std::sqrt(static_cast<double>(p.edm.mode(mode).shots));
  return {p.angles.sensor_sigma_rad, factor * p.edm.u1_m, factor * p.edm.u2_ppm * 1e-6};
}

core::BeamFootprint beam_footprint(const sim::SimInstrument* simulator) {
  const auto& beam = uncertainty_profile(simulator).edm.beam;
  return {std::max(beam.exit_diameter_h_m, beam.exit_diameter_v_m) / 2,
          std::max(beam.divergence_h_rad, beam.divergence_v_rad) / 2};
}

}  // namespace tachy::app
