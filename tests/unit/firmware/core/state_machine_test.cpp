// SPDX-License-Identifier: Apache-2.0
// Table-driven tests of every (state, event) pair of the controller machine.
#include "tachy/core/state_machine.hpp"
#include "tachy/core/overloaded.hpp"

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

using namespace tachy;
using namespace tachy::core;

namespace {

std::string effect_name(const Effect& effect) {
  return std::visit(Overloaded{
                        [](const StartMove&) { return std::string{"start_move"}; },
                        [](const StartFaceChange&) { return std::string{"start_face_change"}; },
                        [](const StartOperation& e) { return "start_operation:" + e.operation; },
                        [](const StartJob&) { return std::string{"start_job"}; },
                        [](const CancelJob&) { return std::string{"cancel_job"}; },
                        [](const StopInstrument&) { return std::string{"stop_instrument"}; },
                        [](const Reject& r) {
                          return std::string{r.reason == Rejection::busy ? "reject:busy" : "reject:link_down"};
                        },
                        [](const PublishState&) { return std::string{"publish_state"}; },
                        [](const ReportFault&) { return std::string{"report_fault"}; },
                        [](const StartLinkProbe&) { return std::string{"start_link_probe"}; },
                        [](const StartNextJob&) { return std::string{"start_next_job"}; },
                    },
                    effect);
}

std::string effects_text(const std::vector<Effect>& effects) {
  std::string text;
  for (const auto& e : effects) {
    if (!text.empty()) text += ' ';
    text += effect_name(e);
  }
  return text;
}

hal::Error err(hal::ErrorCode code) { return {code, "test", std::nullopt}; }

const State kIdle = Idle{};
const State kMoving = Moving{};
const State kMeasuring = Operating{"measure"};
const State kJob = JobRunning{7};
const State kStopping = Stopping{};
const State kFault = Fault{err(hal::ErrorCode::timeout), false};
const State kNoLink = Fault{err(hal::ErrorCode::link_down), true};
const State kStopUnconfirmed = Fault{err(hal::ErrorCode::timeout), true, true};

const Event kMove = MoveRequested{1.0, 1.5};
const Event kFace = FaceChangeRequested{};
const Event kMeasure = OperationRequested{"measure"};
const Event kJobStart = JobStartRequested{9};
const Event kStop = StopRequested{};
const Event kOk = OperationSucceeded{};
const Event kNoTarget = OperationFailed{err(hal::ErrorCode::no_target)};
const Event kTimeout = OperationFailed{err(hal::ErrorCode::timeout)};
const Event kOpLinkDown = OperationFailed{err(hal::ErrorCode::link_down)};
const Event kJobDone = JobEnded{7, std::nullopt};
const Event kJobCancelled = JobEnded{7, err(hal::ErrorCode::cancelled)};
const Event kJobFault = JobEnded{7, err(hal::ErrorCode::motor_error)};
const Event kOtherJobDone = JobEnded{8, std::nullopt};
const Event kStopDone = StopCompleted{};
const Event kStopFailed = StopFailed{err(hal::ErrorCode::timeout)};
const Event kLinkLost = LinkLost{err(hal::ErrorCode::link_down)};
const Event kLinkBack = LinkRestored{};

struct Row {
  const char* state_label;
  State state;
  const char* event_label;
  Event event;
  const char* next;
  const char* effects;
};

// Every state × every event kind. "" effects = unchanged, nothing to do.
const std::vector<Row> kTable = {
    // idle
    {"idle", kIdle, "move", kMove, "moving", "start_move publish_state"},
    {"idle", kIdle, "face", kFace, "moving", "start_face_change publish_state"},
    {"idle", kIdle, "measure", kMeasure, "measuring", "start_operation:measure publish_state"},
    {"idle", kIdle, "job", kJobStart, "job_running", "start_job publish_state"},
    {"idle", kIdle, "stop", kStop, "stopping", "stop_instrument publish_state"},
    {"idle", kIdle, "ok", kOk, "idle", ""},
    {"idle", kIdle, "no_target", kNoTarget, "idle", ""},
    {"idle", kIdle, "job_done", kJobDone, "idle", ""},
    {"idle", kIdle, "stop_done", kStopDone, "idle", ""},
    {"idle", kIdle, "link_lost", kLinkLost, "fault", "report_fault start_link_probe publish_state"},
    {"idle", kIdle, "link_back", kLinkBack, "idle", ""},
    {"idle", kIdle, "stop_failed", kStopFailed, "idle", ""},
    // moving
    {"moving", kMoving, "move", kMove, "moving", "reject:busy"},
    {"moving", kMoving, "face", kFace, "moving", "reject:busy"},
    {"moving", kMoving, "measure", kMeasure, "moving", "reject:busy"},
    {"moving", kMoving, "job", kJobStart, "moving", "reject:busy"},
    {"moving", kMoving, "stop", kStop, "stopping", "stop_instrument publish_state"},
    {"moving", kMoving, "ok", kOk, "idle", "publish_state start_next_job"},
    {"moving", kMoving, "no_target", kNoTarget, "idle", "publish_state start_next_job"},
    {"moving", kMoving, "timeout", kTimeout, "fault", "report_fault stop_instrument publish_state"},
    {"moving", kMoving, "op_link_down", kOpLinkDown, "fault", "report_fault start_link_probe publish_state"},
    {"moving", kMoving, "job_done", kJobDone, "moving", ""},
    {"moving", kMoving, "stop_done", kStopDone, "moving", ""},
    {"moving", kMoving, "link_lost", kLinkLost, "fault", "report_fault start_link_probe publish_state"},
    {"moving", kMoving, "link_back", kLinkBack, "moving", ""},
    {"moving", kMoving, "stop_failed", kStopFailed, "moving", ""},
    // measuring
    {"measuring", kMeasuring, "move", kMove, "measuring", "reject:busy"},
    {"measuring", kMeasuring, "face", kFace, "measuring", "reject:busy"},
    {"measuring", kMeasuring, "measure", kMeasure, "measuring", "reject:busy"},
    {"measuring", kMeasuring, "job", kJobStart, "measuring", "reject:busy"},
    {"measuring", kMeasuring, "stop", kStop, "stopping", "stop_instrument publish_state"},
    {"measuring", kMeasuring, "ok", kOk, "idle", "publish_state start_next_job"},
    {"measuring", kMeasuring, "no_target", kNoTarget, "idle", "publish_state start_next_job"},
    {"measuring", kMeasuring, "timeout", kTimeout, "fault", "report_fault stop_instrument publish_state"},
    {"measuring", kMeasuring, "job_done", kJobDone, "measuring", ""},
    {"measuring", kMeasuring, "stop_done", kStopDone, "measuring", ""},
    {"measuring", kMeasuring, "link_lost", kLinkLost, "fault", "report_fault start_link_probe publish_state"},
    {"measuring", kMeasuring, "link_back", kLinkBack, "measuring", ""},
    {"measuring", kMeasuring, "stop_failed", kStopFailed, "measuring", ""},
    // job running
    {"job", kJob, "move", kMove, "job_running", "reject:busy"},
    {"job", kJob, "face", kFace, "job_running", "reject:busy"},
    {"job", kJob, "measure", kMeasure, "job_running", "reject:busy"},
    {"job", kJob, "job", kJobStart, "job_running", "reject:busy"},
    {"job", kJob, "stop", kStop, "stopping", "cancel_job stop_instrument publish_state"},
    {"job", kJob, "ok", kOk, "job_running", ""},
    {"job", kJob, "no_target", kNoTarget, "job_running", ""},
    {"job", kJob, "job_done", kJobDone, "idle", "publish_state start_next_job"},
    {"job", kJob, "job_cancelled", kJobCancelled, "idle", "publish_state start_next_job"},
    {"job", kJob, "job_fault", kJobFault, "fault", "report_fault stop_instrument publish_state"},
    {"job", kJob, "other_job_done", kOtherJobDone, "job_running", ""},
    {"job", kJob, "stop_done", kStopDone, "job_running", ""},
    {"job", kJob, "link_lost", kLinkLost, "fault", "cancel_job report_fault start_link_probe publish_state"},
    {"job", kJob, "link_back", kLinkBack, "job_running", ""},
    {"job", kJob, "stop_failed", kStopFailed, "job_running", ""},
    // stopping
    {"stopping", kStopping, "move", kMove, "stopping", "reject:busy"},
    {"stopping", kStopping, "face", kFace, "stopping", "reject:busy"},
    {"stopping", kStopping, "measure", kMeasure, "stopping", "reject:busy"},
    {"stopping", kStopping, "job", kJobStart, "stopping", "reject:busy"},
    {"stopping", kStopping, "stop", kStop, "stopping", ""},
    {"stopping", kStopping, "ok", kOk, "stopping", ""},
    {"stopping", kStopping, "no_target", kNoTarget, "stopping", ""},
    {"stopping", kStopping, "job_cancelled", kJobCancelled, "stopping", ""},
    {"stopping", kStopping, "stop_done", kStopDone, "idle", "publish_state start_next_job"},
    {"stopping", kStopping, "link_lost", kLinkLost, "fault", "report_fault start_link_probe publish_state"},
    {"stopping", kStopping, "link_back", kLinkBack, "stopping", ""},
    // a stop the instrument did not confirm waits for the link
    {"stopping", kStopping, "stop_failed", kStopFailed, "fault", "report_fault start_link_probe publish_state"},
    // fault (motors being stopped after a timeout)
    {"fault", kFault, "move", kMove, "fault", "reject:busy"},
    {"fault", kFault, "face", kFace, "fault", "reject:busy"},
    {"fault", kFault, "measure", kMeasure, "fault", "reject:busy"},
    {"fault", kFault, "job", kJobStart, "fault", "reject:busy"},
    {"fault", kFault, "stop", kStop, "fault", ""},
    {"fault", kFault, "ok", kOk, "fault", ""},
    {"fault", kFault, "no_target", kNoTarget, "fault", ""},
    {"fault", kFault, "job_done", kJobDone, "fault", ""},
    {"fault", kFault, "stop_done", kStopDone, "idle", "publish_state start_next_job"},
    {"fault", kFault, "link_lost", kLinkLost, "fault", "report_fault start_link_probe publish_state"},
    {"fault", kFault, "link_back", kLinkBack, "fault", ""},
    {"fault", kFault, "stop_failed", kStopFailed, "fault", "report_fault start_link_probe publish_state"},
    // fault waiting for the link
    {"no_link", kNoLink, "move", kMove, "fault", "reject:link_down"},
    {"no_link", kNoLink, "face", kFace, "fault", "reject:link_down"},
    {"no_link", kNoLink, "measure", kMeasure, "fault", "reject:link_down"},
    {"no_link", kNoLink, "job", kJobStart, "fault", "reject:link_down"},
    {"no_link", kNoLink, "stop", kStop, "fault", "reject:link_down"},
    {"no_link", kNoLink, "ok", kOk, "fault", ""},
    {"no_link", kNoLink, "stop_done", kStopDone, "fault", ""},
    {"no_link", kNoLink, "link_lost", kLinkLost, "fault", ""},
    {"no_link", kNoLink, "link_back", kLinkBack, "idle", "publish_state start_next_job"},
    {"no_link", kNoLink, "stop_failed", kStopFailed, "fault", ""},
    // fault after an unconfirmed stop: once the link is back, stop again first
    {"unconfirmed", kStopUnconfirmed, "move", kMove, "fault", "reject:link_down"},
    {"unconfirmed", kStopUnconfirmed, "stop", kStop, "fault", "reject:link_down"},
    {"unconfirmed", kStopUnconfirmed, "stop_done", kStopDone, "fault", ""},
    {"unconfirmed", kStopUnconfirmed, "stop_failed", kStopFailed, "fault", ""},
    {"unconfirmed", kStopUnconfirmed, "link_lost", kLinkLost, "fault", ""},
    {"unconfirmed", kStopUnconfirmed, "link_back", kLinkBack, "stopping", "stop_instrument publish_state"},
};

}  // namespace

TEST_CASE("every state and event pair follows the table") {
  for (const auto& row : kTable) {
    CAPTURE(row.state_label);
    CAPTURE(row.event_label);
    const Transition t = step(row.state, row.event);
    CHECK(std::string{state_name(t.next)} == row.next);
    CHECK(effects_text(t.effects) == row.effects);
  }
}

TEST_CASE("the table covers every state and every event kind") {
  std::vector<std::string> pairs;
  for (const auto& row : kTable) {
    pairs.push_back(std::string{state_name(row.state)} + "/" + std::string{event_name(row.event)});
  }
  for (const State& s : {kIdle, kMoving, kMeasuring, kJob, kStopping, kFault}) {
    for (const Event& e : {kMove, kFace, kMeasure, kJobStart, kStop, kOk, kNoTarget, kJobDone, kStopDone, kStopFailed,
                           kLinkLost, kLinkBack}) {
      const std::string key = std::string{state_name(s)} + "/" + std::string{event_name(e)};
      CAPTURE(key);
      CHECK(std::find(pairs.begin(), pairs.end(), key) != pairs.end());
    }
  }
}

TEST_CASE("every rejection names the reason") {
  for (const auto& row : kTable) {
    const Transition t = step(row.state, row.event);
    for (const auto& effect : t.effects) {
      if (const auto* r = std::get_if<Reject>(&effect)) {
        CAPTURE(row.state_label);
        CHECK_FALSE(r->message.empty());
      }
    }
  }
}

TEST_CASE("a move carries its target and the fault keeps its error") {
  const Transition t = step(kIdle, kMove);
  REQUIRE(std::holds_alternative<StartMove>(t.effects.front()));
  CHECK(std::get<StartMove>(t.effects.front()).hz_rad == 1.0);
  const Transition f = step(kMoving, kTimeout);
  REQUIRE(std::holds_alternative<Fault>(f.next));
  CHECK(std::get<Fault>(f.next).error.code == hal::ErrorCode::timeout);
  CHECK_FALSE(std::get<Fault>(f.next).waiting_for_link);
}

TEST_CASE("after a fault the machine is idle again once the motors stopped") {
  State s = kIdle;
  s = step(s, kMeasure).next;
  s = step(s, kTimeout).next;
  CHECK(state_name(s) == "fault");
  s = step(s, kStopDone).next;
  CHECK(state_name(s) == "idle");
  // ... and after a lost link once it is back.
  s = step(s, kLinkLost).next;
  CHECK(state_name(step(s, kStopDone).next) == "fault");
  CHECK(state_name(step(s, kLinkBack).next) == "idle");
}

TEST_CASE("a stop the instrument did not confirm ends in fault, never idle, and is repeated once the link is back") {
  State s = kIdle;
  s = step(s, kMove).next;
  s = step(s, kStop).next;
  REQUIRE(state_name(s) == "stopping");
  const Transition failed = step(s, kStopFailed);
  REQUIRE(std::holds_alternative<Fault>(failed.next));
  const auto& fault = std::get<Fault>(failed.next);
  CHECK(fault.waiting_for_link);
  CHECK(fault.stop_unconfirmed);
  CHECK(fault.error.code == hal::ErrorCode::timeout);
  CHECK(fault.error.message.find("did not confirm the stop") != std::string::npos);
  // Commands and further stops are refused while the link is awaited.
  CHECK(effects_text(step(failed.next, kMove).effects) == "reject:link_down");
  // The link is back: the motors are stopped again before the machine is idle.
  s = step(failed.next, kLinkBack).next;
  CHECK(state_name(s) == "stopping");
  CHECK(state_name(step(s, kStopDone).next) == "idle");
  // A stop that fails again waits for the link again.
  CHECK(std::get<Fault>(step(s, kStopFailed).next).stop_unconfirmed);
  // The stop a fault started fails: the same.
  CHECK(std::get<Fault>(step(kFault, kStopFailed).next).stop_unconfirmed);
  // The link was already lost while the stop ran: still waiting, now with a stop owed.
  const Transition late = step(kNoLink, kStopFailed);
  CHECK(std::get<Fault>(late.next).stop_unconfirmed);
  CHECK(effects_text(step(late.next, kLinkBack).effects) == "stop_instrument publish_state");
}

TEST_CASE("a lost link starts the link probe, once") {
  // Entering the wait for the link from any state starts the probe ...
  for (const State& s : {kIdle, kMoving, kMeasuring, kJob, kStopping, kFault}) {
    CAPTURE(std::string{state_name(s)});
    const Transition t = step(s, kLinkLost);
    CHECK(std::get<Fault>(t.next).waiting_for_link);
    CHECK(std::count_if(t.effects.begin(), t.effects.end(),
                        [](const Effect& e) { return std::holds_alternative<StartLinkProbe>(e); }) == 1);
  }
  CHECK(effects_text(step(kMoving, kOpLinkDown).effects) == "report_fault start_link_probe publish_state");
  // ... while waiting already, a second loss does not start another.
  CHECK(effects_text(step(kNoLink, kLinkLost).effects).empty());
  // A fault that does not wait for the link needs no probe.
  CHECK(effects_text(step(kMoving, kTimeout).effects) == "report_fault stop_instrument publish_state");
}

TEST_CASE("becoming idle starts the next queued job, staying idle or busy does not") {
  const auto starts_next = [](const Transition& t) {
    return std::any_of(t.effects.begin(), t.effects.end(),
                       [](const Effect& e) { return std::holds_alternative<StartNextJob>(e); });
  };
  for (const auto& row : kTable) {
    CAPTURE(row.state_label);
    CAPTURE(row.event_label);
    const Transition t = step(row.state, row.event);
    const bool became_idle = !std::holds_alternative<Idle>(row.state) && std::holds_alternative<Idle>(t.next);
    CHECK(starts_next(t) == became_idle);
  }
  CHECK(starts_next(step(kJob, kJobDone)));
  CHECK(starts_next(step(kNoLink, kLinkBack)));
  CHECK_FALSE(starts_next(step(kIdle, kOk)));
}

TEST_CASE("fault classification") {
  CHECK(is_fault(hal::ErrorCode::timeout));
  CHECK(is_fault(hal::ErrorCode::link_down));
  CHECK(is_fault(hal::ErrorCode::motor_error));
  CHECK_FALSE(is_fault(hal::ErrorCode::no_target));
  CHECK_FALSE(is_fault(hal::ErrorCode::cancelled));
  CHECK_FALSE(is_fault(hal::ErrorCode::out_of_range));
}
