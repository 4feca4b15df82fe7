// SPDX-License-Identifier: Apache-2.0
// instrument.measure {faces: 2}: a shot in each face of the same target, both
// journalled as they were read, and their mean through the installed
// instrument model (core/two_face.hpp for the arithmetic).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>

#include <nlohmann/json.hpp>

#include "tachy/app/shot_recorder.hpp"
#include "tachy/core/face_summary.hpp"
#include "tachy/core/instrument_model.hpp"
#include "tachy/core/two_face.hpp"

namespace tachy::app {

/// Directions of the two faces further apart than this are not one target
/// (the instrument or the target moved, or the face change did not turn
/// half a turn): a gross-error guard, far above any collimation or index
/// error an instrument is adjusted to (fractions of a milliradian).
inline constexpr double kMaxFaceSeparationRad = 0.05;

struct TwoFaceShot {
  RecordedShot face_one;  ///< the face I reading (V in (0, π)), journalled
  RecordedShot face_two;  ///< the face II reading (V in (π, 2π)), journalled
  core::TwoFaceMean combined;
  core::FaceTolerance tolerance;
  /// The mean reading through the model, instrument frame (and CAD frame
  /// once a station pose is set).
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> point_cad;
  std::shared_ptr<const core::InstalledModel> model;
  /// Where the instrument was left: always face I.
  hal::Angles final_pointing;
  double instrument_time_s = 0.0;  ///< both shots and both face changes
};

nlohmann::json two_face_json(const TwoFaceShot& shot);
/// instrument.faces.summary.
nlohmann::json face_summary_json(const core::FaceSummary& summary);
/// The schemas of the two answers above (system.schema).
nlohmann::json two_face_measurement_schema();
nlohmann::json face_summary_schema();

}  // namespace tachy::app
