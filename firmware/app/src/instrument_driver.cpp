// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/instrument_driver.hpp"

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/post.hpp>

#include "tachy/app/instrument_calls.hpp"
#include "tachy/app/log.hpp"
#include "tachy/app/rpc_errors.hpp"
#include "tachy/core/overloaded.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::AppError;
using protocol::RpcFailure;

InstrumentDriver::InstrumentDriver(asio::any_io_executor executor, hal::Instrument& instrument,
                                   OperationDeadlines deadlines, EffectSink& sink)
    : executor_(std::move(executor)), instrument_(instrument), deadlines_(deadlines), sink_(sink) {}

InstrumentDriver::~InstrumentDriver() {
  *alive_ = false;
  stop_waiters_.notify_all();
  background_waiters_.notify_all();
}

double InstrumentDriver::instrument_now_s() const {
  return std::chrono::duration<double>(instrument_.clock().now()).count();
}

std::optional<RpcFailure> InstrumentDriver::submit(const core::Event& event) {
  std::optional<RpcFailure> rejected;
  apply(core::step(state_, event), rejected);
  return rejected;
}

RpcFailure InstrumentDriver::failed(const hal::Error& error) {
  submit(core::OperationFailed{error});
  return failure_from(error);
}

void InstrumentDriver::apply(core::Transition transition, std::optional<RpcFailure>& rejected) {
  state_ = std::move(transition.next);
  // Exhaustive (core/overloaded.hpp): an effect added to core::Effect does not
  // compile until it is carried out here.
  const core::Overloaded carry_out{
      // The coroutine that asked for the operation performs it.
      [](const core::StartMove&) {},
      [](const core::StartFaceChange&) {},
      [](const core::StartOperation&) {},
      [&](const core::StartJob& e) { sink_.start_job(e.job_id); },
      [&](const core::CancelJob& e) { sink_.cancel_running_job(e.job_id); },
      [&](const core::StopInstrument&) {
        stop_in_flight_ = true;  // before the coroutine runs, so stop() waits for it
        stop_outcome_ = std::make_shared<std::optional<hal::Error>>();
        asio::co_spawn(executor_, stop_instrument(stop_outcome_), asio::detached);
      },
      [&](const core::Reject& e) {
        const AppError code = e.reason == core::Rejection::busy ? AppError::busy : AppError::link_down;
        rejected = RpcFailure::app(code, e.message, {{"state", core::state_name(state_)}});
      },
      [&](const core::PublishState&) { sink_.publish_state(); },
      [](const core::ReportFault& e) {
        log_error("instrument fault: {} ({})", hal::to_string(e.error.code), e.error.message);
      },
      [&](const core::StartLinkProbe&) { sink_.start_link_probe(); },
      [&](const core::StartNextJob&) {
        // Posted so that the caller finishes its own bookkeeping first.
        asio::post(executor_, [this, alive = alive_] {
          if (*alive) sink_.start_next_job();
        });
      },
  };
  for (const auto& effect : transition.effects) std::visit(carry_out, effect);
}

asio::awaitable<void> InstrumentDriver::stop_instrument(std::shared_ptr<std::optional<hal::Error>> outcome) {
  auto alive = alive_;
  auto result = co_await call_stop(instrument_);
  if (!*alive) co_return;
  stop_in_flight_ = false;
  if (result) {
    submit(core::StopCompleted{});
  } else {
    log_warning("stop not confirmed: {}: {}", hal::to_string(result.error().code), result.error().message);
    *outcome = result.error();
    submit(core::StopFailed{result.error()});
  }
  stop_waiters_.notify_all();
}

asio::awaitable<std::optional<hal::Error>> InstrumentDriver::wait_for_stop() {
  if (!stop_in_flight_) co_return std::nullopt;
  // This stop's outcome: another stop may have begun by the time this waiter runs.
  const auto outcome = stop_outcome_;
  auto alive = alive_;
  co_await stop_waiters_.wait();
  if (!*alive) co_return hal::Error{hal::ErrorCode::cancelled, "the controller shut down", std::nullopt};
  co_return *outcome;
}

void InstrumentDriver::set_background_reading(bool in_flight) {
  background_reading_ = in_flight;
  if (!in_flight) background_waiters_.notify_all();
}

asio::awaitable<void> InstrumentDriver::settle() {
  auto alive = alive_;
  // Each wait ends when what it waits for completed; loop because a new
  // background reading may have started meanwhile.
  while (*alive && (stop_in_flight_ || background_reading_)) {
    if (stop_in_flight_) {
      co_await stop_waiters_.wait();
    } else {
      co_await background_waiters_.wait();
    }
  }
}

}  // namespace tachy::app
