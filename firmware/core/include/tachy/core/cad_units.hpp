// SPDX-License-Identifier: Apache-2.0
// Is a CAD model's size plausible for the unit it was read in? A mesh file
// carries no unit; a model drawn in millimetres and read as metres is a
// thousand times too large, and a registration against it reports a station
// thousands of "metres" from anywhere — with a small σ. The checks below
// catch what no building can be, and when they fail the model is refused
// unless the user gave the unit explicitly; the answer always states the unit
// that was assumed.
//
// Limits (metres, after the unit scale and the up-axis turn):
//   height (z extent) ≤ 1000 m: taller than any building (the tallest,
//     Burj Khalifa, is 828 m); a millimetre model of anything over 1 m fails;
//   horizontal extent ≤ 20 km: ten times the reflectorless range of current
//     robotic total stations (≈ 2 km), so no station can register to it;
//   largest extent ≥ 0.1 m: nothing smaller has a corner worth registering
//     to (a model in kilometres of a room is a few thousandths).
// A centimetre or inch model of a small building can pass these limits; the
// stated extents are there so that the user sees it.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tachy/core/integrity.hpp"

namespace tachy::core {

inline constexpr double kMaxPlausibleHeight_m = 1000.0;
inline constexpr double kMaxPlausibleHorizontalExtent_m = 20'000.0;
inline constexpr double kMinPlausibleExtent_m = 0.1;

/// A common file unit and its scale in metres per unit.
struct FileUnit {
  const char* name;
  double unit_scale;
};

struct CadUnitCheck {
  Eigen::Vector3d extent_m = Eigen::Vector3d::Zero();  ///< bounds_max − bounds_min
  double unit_scale = 1.0;
  Integrity integrity;  ///< height, horizontal extent, smallest size
  /// Common units under which the file's size would pass, for the advice.
  std::vector<FileUnit> plausible_units;

  bool plausible() const { return integrity.good(); }
};

/// Checks a model whose bounds (metres, already scaled by unit_scale) are
/// given. Non-finite bounds fail every check.
CadUnitCheck check_cad_units(const Eigen::Vector3d& bounds_min_m, const Eigen::Vector3d& bounds_max_m,
                             double unit_scale);

/// {unit_scale, unit_scale_given, extent_m: [x, y, z], plausible, integrity,
/// plausible_units: [{unit, unit_scale}]}: what the answer of cad.load says
/// about the unit.
nlohmann::json cad_units_json(const CadUnitCheck& check, bool unit_scale_given);

/// The user's advice for an implausible model, naming the units that would fit.
std::string cad_units_advice(const CadUnitCheck& check);

}  // namespace tachy::core
