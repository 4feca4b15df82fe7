// SPDX-License-Identifier: Apache-2.0
// The controller's state machine as data: states and events are small structs,
// and step(state, event) returns the next state and the effects the shell must
// carry out through the HAL. Pure: no I/O, no clocks, no Asio.
//
// Rules (PROTOCOL.md repeats them for clients):
//  - One instrument operation or one job at a time. A command that needs the
//    instrument while it is busy is rejected with `busy`; jobs started while a
//    job runs are queued by the job table, not by this machine.
//  - `stop` is accepted in every state and pre-empts what runs: the shell
//    cancels the operation or job and stops the motors; the machine waits in
//    `stopping` until the HAL confirms, then returns to `idle`. A stop the
//    instrument did not confirm (StopFailed: no answer, a lost link, an
//    error) leaves the motors in an unknown state: the machine enters
//    `fault` waiting for the link, and once the link is back it stops the
//    motors again before it returns to `idle`.
//  - A failed operation is not a fault: `no_target`, `out_of_range`,
//    `not_supported`, `cancelled` and `busy` end the operation and return to
//    `idle` with the error reported to the requester.
//  - A fault is a failure of the instrument itself: `instrument_timeout`,
//    `motor_error`, `instrument_fault`, `decode_error` enter `fault`; the shell
//    stops the motors (a safe state) and the machine returns to `idle` once the
//    stop completes. `link_down` enters `fault` and stays there until the link
//    is back (LinkRestored); every command meanwhile answers `link_down`.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tachy/hal/error.hpp"
#include "tachy/hal/types.hpp"

namespace tachy::core {

using JobId = std::uint64_t;

// --- states ---------------------------------------------------------------
struct Idle {};
/// A positioning in flight: a move, or a face change (the telescope
/// transits to the other face, hal::Instrument::async_change_face).
struct Moving {};
/// One short instrument operation in flight: an EDM shot, an angle reading,
/// the laser switch or a camera capture.
struct Operating {
  std::string operation;  ///< "measure", "angles", "laser", "capture"
};
struct JobRunning {
  JobId job_id = 0;
};
struct Stopping {};
struct Fault {
  hal::Error error;
  bool waiting_for_link = false;  ///< true after link_down: leaves only on LinkRestored
  /// A stop was not confirmed: LinkRestored stops the motors again first.
  bool stop_unconfirmed = false;
};
using State = std::variant<Idle, Moving, Operating, JobRunning, Stopping, Fault>;

/// Stable state names for the protocol: "idle", "moving", "measuring",
/// "job_running", "stopping", "fault" (Operating is reported as "measuring").
std::string_view state_name(const State& state);

// --- events ---------------------------------------------------------------
struct MoveRequested {
  double hz_rad = 0.0;
  double v_rad = 0.0;
};
/// Transit to the other face: a positioning like a move, to a target the
/// instrument derives from where it points.
struct FaceChangeRequested {};
struct OperationRequested {
  std::string operation;  ///< as in Operating::operation
};
struct JobStartRequested {
  JobId job_id = 0;
};
struct StopRequested {};
/// The operation in flight (move or short operation) has completed.
struct OperationSucceeded {};
struct OperationFailed {
  hal::Error error;
};
struct JobEnded {
  JobId job_id = 0;
  std::optional<hal::Error> error;  ///< set when the job failed on an instrument fault
};
struct StopCompleted {};
/// hal::Instrument::async_stop failed: the instrument did not confirm the stop.
struct StopFailed {
  hal::Error error;
};
struct LinkLost {
  hal::Error error;
};
struct LinkRestored {};
using Event =
    std::variant<MoveRequested, FaceChangeRequested, OperationRequested, JobStartRequested, StopRequested,
                 OperationSucceeded, OperationFailed, JobEnded, StopCompleted, StopFailed, LinkLost, LinkRestored>;

std::string_view event_name(const Event& event);

// --- effects --------------------------------------------------------------
/// Why a request was turned down; maps onto protocol error codes.
enum class Rejection { busy, link_down };

struct StartMove {
  double hz_rad = 0.0;
  double v_rad = 0.0;
};
struct StartFaceChange {};
struct StartOperation {
  std::string operation;
};
struct StartJob {
  JobId job_id = 0;
};
/// Cancel the running job's coroutine (it ends with JobEnded afterwards).
struct CancelJob {
  JobId job_id = 0;
};
/// Call hal::Instrument::async_stop and report StopCompleted when it
/// succeeds, StopFailed when it does not.
struct StopInstrument {};
/// Turn the request down; nothing else changes.
struct Reject {
  Rejection reason;
  std::string message;
};
/// Tell subscribers that the state changed (topic "state").
struct PublishState {};
/// Report a fault to subscribers and the log.
struct ReportFault {
  hal::Error error;
};
/// The machine now waits for the link: ask the instrument periodically and
/// report LinkRestored once it answers (one probe at a time).
struct StartLinkProbe {};
/// The machine became idle: start the next queued job, if any (by a
/// JobStartRequested once the current event's bookkeeping is done).
struct StartNextJob {};
/// The shell visits every alternative (no catch-all), so a new effect does not
/// compile until the shell carries it out.
using Effect = std::variant<StartMove, StartFaceChange, StartOperation, StartJob, CancelJob, StopInstrument, Reject,
                            PublishState, ReportFault, StartLinkProbe, StartNextJob>;

struct Transition {
  State next;
  std::vector<Effect> effects;
};

/// The whole machine. Every (state, event) pair is handled or rejected
/// explicitly; an event that cannot occur in a state (e.g. a stray completion)
/// leaves the state unchanged and carries no effects.
Transition step(const State& state, const Event& event);

/// True for errors that put the machine into `fault` (see the rules above).
bool is_fault(hal::ErrorCode code);

}  // namespace tachy::core
