// SPDX-License-Identifier: Apache-2.0
// The integrity verdict of one reflectorless measurement (instrument.measure):
// what the instrument itself says about the reading. A distance the
// instrument marks as invalid never becomes a measurement (the HAL reports
// no_target); what remains are its warnings — the tilt beyond the
// compensator's range (the angles are not corrected for it, so the point can
// be off by the tilt times the distance), an accuracy it does not
// guarantee, and a weak return whose distance is noisier than specified. Such a reading is journalled and returned, since it was
// measured, but never as good.
#pragma once

#include <cstdint>
#include <string>

#include "tachy/core/integrity.hpp"

namespace tachy::core {

/// Checks the instrument's quality flags (hal::quality::k*).
Integrity measurement_integrity(std::uint32_t quality_flags);

/// What the user can do about the flags that are set; empty when none is.
std::string measurement_advice(std::uint32_t quality_flags);

}  // namespace tachy::core
