// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/cad_units.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>

namespace tachy::core {
namespace {

constexpr std::array<FileUnit, 6> kCommonUnits{{{"m", 1.0},
                                                 {"mm", 1e-3},
                                                 {"cm", 1e-2},
                                                 {"dm", 1e-1},
                                                 {"in", 0.0254},
                                                 {"ft", 0.3048}}};

Integrity size_checks(const Eigen::Vector3d& extent_m) {
  Integrity out;
  out.check("model_height", extent_m.z(), CheckBound::at_most, kMaxPlausibleHeight_m, "m",
            "taller than any building (the tallest is 828 m)");
  out.check("model_horizontal_extent", std::max(extent_m.x(), extent_m.y()), CheckBound::at_most,
            kMaxPlausibleHorizontalExtent_m, "m", "ten times a robotic total station's reflectorless range");
  out.check("model_size", extent_m.maxCoeff(), CheckBound::at_least, kMinPlausibleExtent_m, "m",
            "smaller than any structure with a corner to register to");
  return out;
}

}  // namespace

CadUnitCheck check_cad_units(const Eigen::Vector3d& bounds_min_m, const Eigen::Vector3d& bounds_max_m,
                             double unit_scale) {
  CadUnitCheck out;
  out.unit_scale = unit_scale;
  out.extent_m = bounds_max_m - bounds_min_m;
  if (!out.extent_m.allFinite()) out.extent_m.setConstant(std::nan(""));
  out.integrity = size_checks(out.extent_m);
  if (unit_scale > 0.0 && out.extent_m.allFinite()) {
    const Eigen::Vector3d file_extent = out.extent_m / unit_scale;
    for (const auto& unit : kCommonUnits) {
      if (size_checks(file_extent * unit.unit_scale).good()) out.plausible_units.push_back(unit);
    }
  }
  return out;
}

nlohmann::json cad_units_json(const CadUnitCheck& check, bool unit_scale_given) {
  nlohmann::json units = nlohmann::json::array();
  for (const auto& u : check.plausible_units) units.push_back({{"unit", u.name}, {"unit_scale", u.unit_scale}});
  return {{"unit_scale", check.unit_scale},
          {"unit_scale_given", unit_scale_given},
          {"extent_m",
           {finite_or_null(check.extent_m.x()), finite_or_null(check.extent_m.y()), finite_or_null(check.extent_m.z())}},
          {"plausible", check.plausible()},
          {"integrity", integrity_json(check.integrity)},
          {"plausible_units", std::move(units)}};
}

std::string cad_units_advice(const CadUnitCheck& check) {
  std::string fits;
  for (const auto& u : check.plausible_units) {
    if (u.unit_scale == check.unit_scale) continue;
    if (!fits.empty()) fits += ", ";
    fits += fmt::format("{} (unit_scale {})", u.name, u.unit_scale);
  }
  const std::string size = fmt::format("{:.4g} x {:.4g} x {:.4g} m", check.extent_m.x(), check.extent_m.y(),
                                       check.extent_m.z());
  if (fits.empty()) {
    return fmt::format("read with unit_scale {} the model is {}, which no building is; check the file, or give "
                       "unit_scale explicitly to load it as it is",
                       check.unit_scale, size);
  }
  return fmt::format("read with unit_scale {} the model is {}, which no building is; if the file is in {}, give "
                     "that unit_scale; give unit_scale explicitly to load it as it is",
                     check.unit_scale, size, fits);
}

}  // namespace tachy::core
