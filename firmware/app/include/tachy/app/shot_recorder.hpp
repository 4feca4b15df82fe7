// SPDX-License-Identifier: Apache-2.0
// Every EDM shot goes through here: it is journalled durably before anyone is
// told about it, then published on event.measurements.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "tachy/app/event_bus.hpp"
#include "tachy/core/instrument_model_document.hpp"
#include "tachy/core/journal_record.hpp"
#include "tachy/core/state_machine.hpp"
#include "tachy/hal/types.hpp"
#include "tachy/protocol/json_rpc.hpp"

namespace tachy::app {

/// Appends a record durably (fsync) and returns its id, or an error message.
/// The controller tells no client about a measurement before this returned.
using JournalAppend = std::function<std::variant<std::uint64_t, std::string>(core::JournalRecord)>;

/// A shot as the instrument gave it, and as it was journalled (with its id).
struct RecordedShot {
  hal::Measurement raw;
  core::JournalRecord record;
  /// The installed model's own covariance of record.p_instrument (m²,
  /// instrument frame): zero for the identity and a chain without one.
  Eigen::Matrix3d model_covariance = Eigen::Matrix3d::Zero();
};

/// Which job took a shot, if one did.
struct ShotOrigin {
  core::JobId job_id = 0;
  std::string job_kind;
};

class ShotRecorder {
 public:
  ShotRecorder(JournalAppend journal, EventBus& events, std::string station)
      : journal_(std::move(journal)),
        events_(events),
        station_(std::move(station)),
        model_(std::make_shared<const core::InstalledModel>(core::identity_model())) {}

  /// Journals the shot (with CAD coordinates once the station is registered)
  /// and publishes it; journal_error when the journal refused it.
  std::variant<RecordedShot, protocol::RpcFailure> record(const hal::Measurement& m,
                                                          const std::optional<ShotOrigin>& origin);

  /// The station pose from registration; measurements then also carry p_cad.
  void set_station_pose(std::optional<Eigen::Isometry3d> T_cad_instrument) {
    T_cad_instrument_ = std::move(T_cad_instrument);
  }
  const std::optional<Eigen::Isometry3d>& station_pose() const { return T_cad_instrument_; }

  /// The instrument model every later shot's point comes from (never null).
  void set_instrument_model(std::shared_ptr<const core::InstalledModel> model) { model_ = std::move(model); }
  const std::shared_ptr<const core::InstalledModel>& instrument_model() const { return model_; }

 private:
  JournalAppend journal_;
  EventBus& events_;
  std::string station_;
  std::optional<Eigen::Isometry3d> T_cad_instrument_;
  std::shared_ptr<const core::InstalledModel> model_;
};

}  // namespace tachy::app
