// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/fit_result.hpp"

namespace tachy::geometry {

std::string_view to_string(FitErrc code) {
  switch (code) {
    case FitErrc::kEmptyInput: return "empty_input";
    case FitErrc::kTooFewPoints: return "too_few_points";
    case FitErrc::kNonFiniteInput: return "non_finite_input";
    case FitErrc::kCoincidentPoints: return "coincident_points";
    case FitErrc::kCollinearPoints: return "collinear_points";
    case FitErrc::kSizeMismatch: return "size_mismatch";
    case FitErrc::kInvalidArgument: return "invalid_argument";
    case FitErrc::kAmbiguousOrientation: return "ambiguous_orientation";
    case FitErrc::kNoConsensus: return "no_consensus";
  }
  return "unknown";
}

}  // namespace tachy::geometry
