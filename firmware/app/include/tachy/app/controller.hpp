// SPDX-License-Identifier: Apache-2.0
// The shell around the pure state machine (core/state_machine.hpp), put
// together from its parts: the InstrumentDriver (state and effects), the
// ShotRecorder (journal first, then events), the JobRunner (queue), the
// AnglesStream, the LinkProbe and the ReadingCoalescer. Its methods return
// typed results; the RPC methods turn them into JSON (instrument_json.hpp).
#pragma once

#include <Eigen/Geometry>
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/awaitable.hpp>
#include <optional>
#include <string>
#include <variant>

#include "tachy/app/angles_stream.hpp"
#include "tachy/app/event_bus.hpp"
#include "tachy/app/instrument_driver.hpp"
#include "tachy/app/instrument_json.hpp"
#include "tachy/app/job_context.hpp"
#include "tachy/app/job_runner.hpp"
#include "tachy/app/link_probe.hpp"
#include "tachy/app/reading_coalescer.hpp"
#include "tachy/app/scan_job.hpp"
#include "tachy/app/shot_recorder.hpp"
#include "tachy/app/two_face_shot.hpp"
#include "tachy/core/face_summary.hpp"
#include "tachy/core/job_table.hpp"
#include "tachy/core/pointing_cost.hpp"
#include "tachy/core/state_machine.hpp"
#include "tachy/hal/instrument.hpp"
#include "tachy/protocol/json_rpc.hpp"

namespace tachy::app {

struct ControllerConfig {
  OperationDeadlines deadlines;
  std::string station = "station";
  /// Servo model used to order scan.points by slew time (TSP cost).
  hal::ServoModel servo;
  /// Ceiling of the angles event stream.
  double max_angles_rate_hz = 50.0;
};

template <typename T>
using Answer = std::variant<T, protocol::RpcFailure>;

class Controller final : private EffectSink {
 public:
  Controller(boost::asio::any_io_executor executor, hal::Instrument& instrument, EventBus& events,
             JournalAppend journal, ControllerConfig config);
  ~Controller();
  Controller(const Controller&) = delete;
  Controller& operator=(const Controller&) = delete;

  // Instrument operations, one at a time through the state machine.
  /// The identity (read once, while idle, then answered from the cache).
  boost::asio::awaitable<Answer<hal::InstrumentInfo>> info();
  boost::asio::awaitable<AnglesReading> angles();
  /// Aims the corrected line of sight along (hz, v) of eqn. 4.4: the
  /// instrument model's inverse gives the encoder command (the identity
  /// commands (hz, v) itself).
  boost::asio::awaitable<Answer<AimedMove>> move(double hz_rad, double v_rad);
  /// One EDM shot, journalled before it is answered.
  boost::asio::awaitable<Answer<RecordedShot>> measure(hal::EdmMode mode);
  /// Transits to the other face (a positioning, state `moving`).
  boost::asio::awaitable<Answer<AimedMove>> change_face();
  /// A shot in the current face, a face change, a shot in the other face,
  /// and back to face I if it started there (controller_faces.cpp); both
  /// shots journalled, their mean through the instrument model.
  boost::asio::awaitable<Answer<TwoFaceShot>> measure_two_faces(hal::EdmMode mode);
  /// The face I/II differences of every two-face measurement since the
  /// daemon started or the summary was cleared.
  core::FaceSummary face_summary() const { return faces_.summary(); }
  void clear_face_summary() { faces_.clear(); }
  /// Switches the laser pointer; the failure if it did not.
  boost::asio::awaitable<std::optional<protocol::RpcFailure>> laser(bool on);
  /// One camera image at the current pointing (the telescope camera).
  boost::asio::awaitable<Answer<hal::CameraImage>> capture();
  /// Pre-empts whatever runs (operation or job, and every queued job); answers
  /// once the instrument confirmed the stop.
  boost::asio::awaitable<Answer<StopResult>> stop();

  // Jobs (JobRunner).
  Answer<JobTicket> submit_job(std::string kind, nlohmann::json params, std::size_t total_steps, JobBody body);
  /// A job that measures a fixed path of directions (scan.*).
  Answer<JobTicket> submit_scan(std::string kind, nlohmann::json params, ScanPlan plan);
  Answer<const core::JobRecord*> cancel_job(core::JobId id) { return jobs_.cancel(id); }
  const core::JobTable& jobs() const { return jobs_.table(); }
  /// The servo model of the instrument's description once it was read,
  /// else the configured one (ControllerConfig::servo).
  const hal::ServoModel& servo() const { return cached_info_ ? cached_info_->servo : config_.servo; }

  const core::State& state() const { return driver_.state(); }

  /// The station pose from registration; measurements then also carry p_cad.
  void set_station_pose(std::optional<Eigen::Isometry3d> T_cad_instrument) {
    recorder_.set_station_pose(std::move(T_cad_instrument));
  }
  const std::optional<Eigen::Isometry3d>& station_pose() const { return recorder_.station_pose(); }

  /// The instrument model applied to every later shot and aim (never null).
  void set_instrument_model(std::shared_ptr<const core::InstalledModel> model) {
    recorder_.set_instrument_model(std::move(model));
  }
  const std::shared_ptr<const core::InstalledModel>& instrument_model() const { return recorder_.instrument_model(); }

  /// The last known pointing (from the latest reading, move or shot).
  std::optional<core::Direction> last_pointing() const { return last_pointing_; }

  /// Rate of the angles event stream (0 stops it), clamped to the ceiling.
  void set_angles_rate(double rate_hz) { angles_stream_.set_rate(rate_hz); }

 private:
  friend class JobContext;

  // EffectSink
  void start_job(core::JobId id) override;
  void cancel_running_job(core::JobId id) override { jobs_.request_cancel(id); }
  void start_next_job() override { jobs_.start_next(); }
  void start_link_probe() override { link_probe_.start(); }
  void publish_state() override;

  /// One encoder reading through the state machine (angles() without settling).
  boost::asio::awaitable<AnglesReading> read_angles();
  /// Journals a shot and remembers its pointing.
  Answer<RecordedShot> record(const hal::Measurement& m, const std::optional<ShotOrigin>& origin);

  boost::asio::any_io_executor executor_;
  EventBus& events_;
  ControllerConfig config_;
  InstrumentDriver driver_;
  ShotRecorder recorder_;
  JobRunner jobs_;
  LinkProbe link_probe_;
  ReadingCoalescer readings_;
  AnglesStream angles_stream_;
  std::optional<core::Direction> last_pointing_;
  std::optional<hal::InstrumentInfo> cached_info_;
  core::FaceDifferenceLog faces_;
};

/// A typed answer as the protocol's outcome: the value through `to_json`, or the failure.
template <typename T, typename ToJson>
protocol::Outcome to_outcome(Answer<T> answer, ToJson&& to_json) {
  if (auto* failure = std::get_if<protocol::RpcFailure>(&answer)) return std::move(*failure);
  return std::forward<ToJson>(to_json)(std::get<T>(answer));
}

}  // namespace tachy::app
