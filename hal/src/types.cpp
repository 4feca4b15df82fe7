// SPDX-License-Identifier: Apache-2.0
#include "tachy/hal/types.hpp"

#include <array>
#include <utility>

namespace tachy::hal {
namespace {

constexpr std::array<std::pair<EdmMode, std::string_view>, 4> kEdmModeNames{{
    {EdmMode::standard, "standard"},
    {EdmMode::fast, "fast"},
    {EdmMode::tracking, "tracking"},
    {EdmMode::average, "average"},
}};

constexpr std::array<std::pair<std::uint32_t, std::string_view>, 3> kFlagNames{{
    {quality::kNoFullCorrection, "no_full_correction"},
    {quality::kAccuracyNotGuaranteed, "accuracy_not_guaranteed"},
    {quality::kWeakSignal, "weak_signal"},
}};

}  // namespace

std::string_view to_string(EdmMode mode) {
  for (const auto& [value, name] : kEdmModeNames) {
    if (value == mode) return name;
  }
  return "standard";
}

std::optional<EdmMode> edm_mode_from_string(std::string_view name) {
  for (const auto& [value, text] : kEdmModeNames) {
    if (text == name) return value;
  }
  return std::nullopt;
}

std::vector<std::string> quality_flag_names(std::uint32_t flags) {
  std::vector<std::string> names;
  for (const auto& [bit, name] : kFlagNames) {
    if ((flags & bit) != 0) names.emplace_back(name);
  }
  return names;
}

}  // namespace tachy::hal
