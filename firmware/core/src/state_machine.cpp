// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/state_machine.hpp"

#include <type_traits>

#include "tachy/core/overloaded.hpp"

namespace tachy::core {
namespace {

bool is_command(const Event& event) {
  return std::holds_alternative<MoveRequested>(event) || std::holds_alternative<FaceChangeRequested>(event) ||
         std::holds_alternative<OperationRequested>(event) || std::holds_alternative<JobStartRequested>(event);
}

/// Builds a transition effect by effect (an initializer list of variants
/// holding strings trips g++ 12's -Wmaybe-uninitialized).
template <typename... Effects>
Transition to(State next, Effects&&... effects) {
  Transition t{std::move(next), {}};
  t.effects.reserve(sizeof...(effects));
  (t.effects.emplace_back(std::forward<Effects>(effects)), ...);
  return t;
}

Transition unchanged(const State& state) { return to(state); }

/// Every way back to idle frees the instrument for the next queued job.
Transition become_idle() { return to(Idle{}, PublishState{}, StartNextJob{}); }

Transition reject(const State& state, Rejection reason, std::string message) {
  return to(state, Reject{reason, std::move(message)});
}

Transition lose_link(const hal::Error& error, std::vector<Effect> first = {}) {
  first.push_back(ReportFault{error});
  first.push_back(StartLinkProbe{});
  first.push_back(PublishState{});
  Transition t{Fault{error, true}, std::move(first)};
  return t;
}

/// A stop the instrument did not confirm: whatever the HAL said (no answer,
/// a lost link, an error code), the motors may still turn and nothing tells
/// the controller otherwise, so it waits for the link and stops again then.
Transition stop_unconfirmed(const hal::Error& error) {
  hal::Error fault = error;
  fault.message = "the instrument did not confirm the stop" + (error.message.empty() ? "" : ": " + error.message);
  return to(Fault{fault, true, true}, ReportFault{fault}, StartLinkProbe{}, PublishState{});
}

/// The end of an operation or job: success and plain failures go back to
/// idle; instrument faults stop the motors first; a lost link waits.
Transition finish(const std::optional<hal::Error>& error) {
  if (!error || !is_fault(error->code)) return become_idle();
  if (error->code == hal::ErrorCode::link_down) return lose_link(*error);
  return to(Fault{*error, false}, ReportFault{*error}, StopInstrument{}, PublishState{});
}

Transition from_idle(const Idle& state, const Event& event) {
  return std::visit(Overloaded{
                        [](const MoveRequested& e) -> Transition {
                          return to(Moving{}, StartMove{e.hz_rad, e.v_rad}, PublishState{});
                        },
                        [](const FaceChangeRequested&) -> Transition {
                          return to(Moving{}, StartFaceChange{}, PublishState{});
                        },
                        [](const OperationRequested& e) -> Transition {
                          return to(Operating{e.operation}, StartOperation{e.operation}, PublishState{});
                        },
                        [](const JobStartRequested& e) -> Transition {
                          return to(JobRunning{e.job_id}, StartJob{e.job_id}, PublishState{});
                        },
                        // Stopping an idle instrument still halts the motors (e.g. a manual turn).
                        [](const StopRequested&) -> Transition {
                          return to(Stopping{}, StopInstrument{}, PublishState{});
                        },
                        [](const LinkLost& e) -> Transition { return lose_link(e.error); },
                        [&](const auto&) -> Transition { return unchanged(state); },
                    },
                    event);
}

Transition from_operation(const State& state, const Event& event) {
  if (is_command(event)) {
    return reject(state, Rejection::busy, std::string{"the instrument is "} + std::string{state_name(state)});
  }
  return std::visit(Overloaded{
                        [](const StopRequested&) -> Transition {
                          return to(Stopping{}, StopInstrument{}, PublishState{});
                        },
                        [](const OperationSucceeded&) -> Transition { return finish(std::nullopt); },
                        [](const OperationFailed& e) -> Transition { return finish(e.error); },
                        [](const LinkLost& e) -> Transition { return lose_link(e.error); },
                        [&](const auto&) -> Transition { return unchanged(state); },
                    },
                    event);
}

Transition from_job(const JobRunning& job, const Event& event) {
  if (is_command(event)) {
    return reject(job, Rejection::busy, "job " + std::to_string(job.job_id) + " is running");
  }
  return std::visit(Overloaded{
                        [&](const StopRequested&) -> Transition {
                          return to(Stopping{}, CancelJob{job.job_id}, StopInstrument{}, PublishState{});
                        },
                        [&](const JobEnded& e) -> Transition {
                          if (e.job_id != job.job_id) return unchanged(job);
                          return finish(e.error);
                        },
                        [&](const LinkLost& e) -> Transition { return lose_link(e.error, {CancelJob{job.job_id}}); },
                        [&](const auto&) -> Transition { return unchanged(job); },
                    },
                    event);
}

Transition from_stopping(const Stopping& state, const Event& event) {
  if (is_command(event)) return reject(state, Rejection::busy, "the instrument is stopping");
  return std::visit(Overloaded{
                        [](const StopCompleted&) -> Transition { return become_idle(); },
                        [](const StopFailed& e) -> Transition { return stop_unconfirmed(e.error); },
                        [](const LinkLost& e) -> Transition { return lose_link(e.error); },
                        // A second stop joins the one under way; completions of the
                        // cancelled operation or job are expected here.
                        [&](const auto&) -> Transition { return unchanged(state); },
                    },
                    event);
}

Transition from_fault(const Fault& fault, const Event& event) {
  const std::string why = "instrument fault: " + std::string{hal::to_string(fault.error.code)} +
                          (fault.error.message.empty() ? "" : " (" + fault.error.message + ")");
  if (is_command(event)) return reject(fault, fault.waiting_for_link ? Rejection::link_down : Rejection::busy, why);
  return std::visit(Overloaded{
                        [&](const StopRequested&) -> Transition {
                          // Without a link a stop cannot reach the instrument; otherwise
                          // the stop that entered the fault is already under way.
                          if (fault.waiting_for_link) return reject(fault, Rejection::link_down, why);
                          return unchanged(fault);
                        },
                        [&](const StopCompleted&) -> Transition {
                          if (fault.waiting_for_link) return unchanged(fault);
                          return become_idle();
                        },
                        [&](const StopFailed& e) -> Transition {
                          if (!fault.waiting_for_link) return stop_unconfirmed(e.error);
                          // Already waiting (the link went down meanwhile): remember
                          // that the motors still need a stop once it is back.
                          Fault still = fault;
                          still.stop_unconfirmed = true;
                          return to(still);
                        },
                        [&](const LinkLost& e) -> Transition {
                          if (fault.waiting_for_link) return unchanged(fault);
                          return lose_link(e.error);
                        },
                        [&](const LinkRestored&) -> Transition {
                          if (!fault.waiting_for_link) return unchanged(fault);
                          if (fault.stop_unconfirmed) return to(Stopping{}, StopInstrument{}, PublishState{});
                          return become_idle();
                        },
                        [&](const auto&) -> Transition { return unchanged(fault); },
                    },
                    event);
}

}  // namespace

bool is_fault(hal::ErrorCode code) {
  switch (code) {
    case hal::ErrorCode::timeout:
    case hal::ErrorCode::motor_error:
    case hal::ErrorCode::instrument_fault:
    case hal::ErrorCode::decode_error:
    case hal::ErrorCode::link_down:
      return true;
    case hal::ErrorCode::no_target:
    case hal::ErrorCode::not_supported:
    case hal::ErrorCode::cancelled:
    case hal::ErrorCode::busy:
    case hal::ErrorCode::out_of_range:
      return false;
  }
  return true;
}

std::string_view state_name(const State& state) {
  return std::visit(Overloaded{
                        [](const Idle&) { return std::string_view{"idle"}; },
                        [](const Moving&) { return std::string_view{"moving"}; },
                        [](const Operating&) { return std::string_view{"measuring"}; },
                        [](const JobRunning&) { return std::string_view{"job_running"}; },
                        [](const Stopping&) { return std::string_view{"stopping"}; },
                        [](const Fault&) { return std::string_view{"fault"}; },
                    },
                    state);
}

std::string_view event_name(const Event& event) {
  return std::visit(Overloaded{
                        [](const MoveRequested&) { return std::string_view{"move_requested"}; },
                        [](const FaceChangeRequested&) { return std::string_view{"face_change_requested"}; },
                        [](const OperationRequested&) { return std::string_view{"operation_requested"}; },
                        [](const JobStartRequested&) { return std::string_view{"job_start_requested"}; },
                        [](const StopRequested&) { return std::string_view{"stop_requested"}; },
                        [](const OperationSucceeded&) { return std::string_view{"operation_succeeded"}; },
                        [](const OperationFailed&) { return std::string_view{"operation_failed"}; },
                        [](const JobEnded&) { return std::string_view{"job_ended"}; },
                        [](const StopCompleted&) { return std::string_view{"stop_completed"}; },
                        [](const StopFailed&) { return std::string_view{"stop_failed"}; },
                        [](const LinkLost&) { return std::string_view{"link_lost"}; },
                        [](const LinkRestored&) { return std::string_view{"link_restored"}; },
                    },
                    event);
}

Transition step(const State& state, const Event& event) {
  return std::visit(Overloaded{
                        [&](const Idle& s) { return from_idle(s, event); },
                        [&](const Moving&) { return from_operation(state, event); },
                        [&](const Operating&) { return from_operation(state, event); },
                        [&](const JobRunning& s) { return from_job(s, event); },
                        [&](const Stopping& s) { return from_stopping(s, event); },
                        [&](const Fault& s) { return from_fault(s, event); },
                    },
                    state);
}

}  // namespace tachy::core
