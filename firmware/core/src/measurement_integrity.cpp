// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/measurement_integrity.hpp"

#include "tachy/hal/types.hpp"

namespace tachy::core {

Integrity measurement_integrity(std::uint32_t quality_flags) {
  Integrity out;
  out.check("tilt_compensated", (quality_flags & hal::quality::kNoFullCorrection) ? 0.0 : 1.0, CheckBound::at_least, 1.0,
            "", "the instrument corrected the reading for its tilt (compensator within range)");
  out.check("accuracy_guaranteed", (quality_flags & hal::quality::kAccuracyNotGuaranteed) ? 0.0 : 1.0,
            CheckBound::at_least, 1.0, "", "the instrument guarantees the reading's accuracy");
  out.check("signal_strong", (quality_flags & hal::quality::kWeakSignal) ? 0.0 : 1.0, CheckBound::at_least, 1.0, "",
            "the EDM return was strong enough for the specified distance accuracy");
  return out;
}

std::string measurement_advice(std::uint32_t quality_flags) {
  std::string out;
  if (quality_flags & hal::quality::kNoFullCorrection) {
    out = "the instrument is tilted beyond its compensator's range: level it and measure again";
  }
  if (quality_flags & hal::quality::kAccuracyNotGuaranteed) {
    if (!out.empty()) out += "; ";
    out += "the instrument does not guarantee this reading's accuracy (e.g. it moved or the compensator was "
           "settling): measure again";
  }
  if (quality_flags & hal::quality::kWeakSignal) {
    if (!out.empty()) out += "; ";
    out += "the EDM return was weak (a dark, distant or grazing surface), so the distance is noisier than "
           "specified: measure again in the average mode or aim at a better surface";
  }
  return out;
}

}  // namespace tachy::core
