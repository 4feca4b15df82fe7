// SPDX-License-Identifier: Apache-2.0
// The installed instrument model as a JSON document: what the controller
// keeps in its state directory and what instrument.model reports. Pure: the
// shell (firmware/app/instrument_model_store) owns the file and its atomic
// replacement; this file turns a model into text and text back into a model,
// refusing anything incomplete or inconsistent.
//
// {"format": "tachy.instrument_model", "version": 2, "id": "dh-1a2b3c4d",
//  "kind": "dh", "dh": {"links": [{"d_m", "gamma_offset_rad", "a_m",
//  "alpha_rad"} × 2], "base": {"rotation": [[3] × 3], "t_m": [3]},
//  "edm_tool": {…}, "camera_tool": {…}},
//  "origin": {"source": "calibrate.dh", "job_id": 4, "installed_utc": "…",
//             "residuals": {…}},
//  "covariance": {"parameters": […], "matrix": […], "sigma0_m", "degrees_of_freedom"}}
// covariance (version 2) is the refinement's a-posteriori covariance of the
// chain's parameters (calibration_covariance.hpp), kind dh only and
// optional: a chain without one (installed by hand, or a version 1 document
// written before it existed, which still loads) adds no model term to a
// point's stated covariance. The id names the chain alone, so the same chain
// has the same id with or without a covariance.
// Rotations are stored as matrices, not Euler angles: the tool rotations sit
// at the gimbal lock of eqn. A.5 (calibration_model.hpp), where a round trip
// through angles loses digits. Doubles are written in their shortest
// round-trip form, so a model read back is bit-identical.
// The identity has kind "identity", id "identity" and no "dh".
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include "tachy/core/calibration_covariance.hpp"
#include "tachy/core/instrument_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

namespace tachy::core {

inline constexpr int kInstrumentModelDocumentVersion = 2;
/// The oldest version this firmware still reads (1: no covariance).
inline constexpr int kOldestInstrumentModelDocumentVersion = 1;
inline constexpr std::string_view kInstrumentModelFormat = "tachy.instrument_model";
/// A document is a few kilobytes; anything far longer is not one.
inline constexpr std::size_t kMaxInstrumentModelDocumentBytes = 256 * 1024;

/// Where an installed model came from.
struct ModelOrigin {
  std::string source = "default";       ///< "default", "calibrate.dh" or "instrument.model.set"
  std::optional<std::uint64_t> job_id;  ///< the calibrate.dh job that extracted it
  std::string installed_utc;            ///< ISO-8601 UTC, empty for the default
  /// The extraction's model errors (calibrate.dh "errors"), null when unknown.
  nlohmann::json residuals;
};

/// The model the controller applies, with its identity and origin.
struct InstalledModel {
  std::string id = "identity";  ///< "identity" or "dh-" + 8 hex digits of the chain's crc32c
  InstrumentModel model;
  ModelOrigin origin;
  /// The chain's parameter covariance, when its extraction stated one.
  std::optional<ParameterCovariance> covariance;
};

/// The default: the identity, origin "default".
InstalledModel identity_model();

/// A chain with its content id, the given origin and, optionally, its
/// parameter covariance (which must pass check_parameter_covariance).
InstalledModel installed_chain(geometry::DhModel chain, ModelOrigin origin,
                               std::optional<ParameterCovariance> covariance = std::nullopt);

/// The model's own covariance of the point it gives a reading (m²): zero for
/// the identity and for a chain without a covariance.
Eigen::Matrix3d model_point_covariance(const InstalledModel& installed, const geometry::Polar& reading);

/// The "dh" object of the document.
nlohmann::json dh_chain_json(const geometry::DhModel& chain);
/// A "dh" object read back, or why it is refused (the field named, e.g.
/// "dh.links[1].a_m is not a finite number", "dh.base.rotation is not a proper rotation").
std::variant<geometry::DhModel, std::string> dh_chain_from_json(const nlohmann::json& dh);

/// The id of a chain: "dh-" + crc32c of the compact text of dh_chain_json.
std::string chain_id(const geometry::DhModel& chain);

/// The whole document (also instrument.model's answer).
nlohmann::json model_document(const InstalledModel& installed);
/// Parses and validates a document's text. Refused: not JSON, longer than
/// kMaxInstrumentModelDocumentBytes, another format or a version outside
/// kOldest… … kInstrumentModelDocumentVersion, a missing or mistyped field, a
/// non-finite number, an improper rotation, an id that does not match the
/// chain (a file edited by hand or damaged), a covariance that fails
/// check_parameter_covariance or comes with the identity or in version 1.
std::variant<InstalledModel, std::string> parse_model_document(std::string_view text);

}  // namespace tachy::core
