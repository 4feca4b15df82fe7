// SPDX-License-Identifier: Apache-2.0
// Coroutine faces of the HAL's callback operations, for the daemon's shell.
// The HAL hands results to std::function handlers (its headers carry no
// Asio); these wrappers turn each into an awaitable on the daemon's executor.
#pragma once

#include <boost/asio/async_result.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <memory>
#include <utility>

#include "tachy/hal/instrument.hpp"

namespace tachy::app {

namespace detail {

/// Starts `start(handler)` and resumes the coroutine with the Result it
/// reports. The Asio handler is move-only, the HAL's std::function must be
/// copyable: a shared_ptr bridges the two, and the HAL's exactly-once rule
/// makes the single move out of it safe.
template <typename T, typename Start>
boost::asio::awaitable<hal::Result<T>> await_hal(Start start) {
  return boost::asio::async_initiate<decltype(boost::asio::use_awaitable), void(hal::Result<T>)>(
      [start = std::move(start)](auto handler) mutable {
        auto shared = std::make_shared<decltype(handler)>(std::move(handler));
        start([shared](hal::Result<T> result) mutable { std::move (*shared)(std::move(result)); });
      },
      boost::asio::use_awaitable);
}

}  // namespace detail

inline boost::asio::awaitable<hal::Result<hal::InstrumentInfo>> call_info(hal::Instrument& instrument,
                                                                          hal::Timeout timeout) {
  return detail::await_hal<hal::InstrumentInfo>(
      [&instrument, timeout](auto handler) { instrument.async_info(timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::Angles>> call_angles(hal::Instrument& instrument,
                                                                   hal::Timeout timeout) {
  return detail::await_hal<hal::Angles>(
      [&instrument, timeout](auto handler) { instrument.async_angles(timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::MoveResult>> call_move_to(hal::Instrument& instrument, double hz_rad,
                                                                        double v_rad, hal::Timeout timeout) {
  return detail::await_hal<hal::MoveResult>([&instrument, hz_rad, v_rad, timeout](auto handler) {
    instrument.async_move_to(hz_rad, v_rad, timeout, std::move(handler));
  });
}

inline boost::asio::awaitable<hal::Result<hal::MoveResult>> call_change_face(hal::Instrument& instrument,
                                                                             hal::Timeout timeout) {
  return detail::await_hal<hal::MoveResult>(
      [&instrument, timeout](auto handler) { instrument.async_change_face(timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::Measurement>> call_measure(hal::Instrument& instrument,
                                                                         hal::EdmMode mode, hal::Timeout timeout) {
  return detail::await_hal<hal::Measurement>(
      [&instrument, mode, timeout](auto handler) { instrument.async_measure(mode, timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::Done>> call_laser(hal::Instrument& instrument, bool on,
                                                                hal::Timeout timeout) {
  return detail::await_hal<hal::Done>(
      [&instrument, on, timeout](auto handler) { instrument.async_laser(on, timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::CameraImage>> call_capture(hal::Instrument& instrument,
                                                                         hal::Timeout timeout) {
  return detail::await_hal<hal::CameraImage>(
      [&instrument, timeout](auto handler) { instrument.async_capture(timeout, std::move(handler)); });
}

inline boost::asio::awaitable<hal::Result<hal::BasePoint>> call_point_at_distance(hal::Instrument& instrument,
                                                                                  double distance_m,
                                                                                  hal::Timeout timeout) {
  return detail::await_hal<hal::BasePoint>([&instrument, distance_m, timeout](auto handler) {
    instrument.async_point_at_distance(distance_m, timeout, std::move(handler));
  });
}

inline boost::asio::awaitable<hal::Result<hal::BasePoint>> call_point_at_pixel(hal::Instrument& instrument, double u_px,
                                                                               double v_px, double ray_length_m,
                                                                               hal::Timeout timeout) {
  return detail::await_hal<hal::BasePoint>([&instrument, u_px, v_px, ray_length_m, timeout](auto handler) {
    instrument.async_point_at_pixel(u_px, v_px, ray_length_m, timeout, std::move(handler));
  });
}

inline boost::asio::awaitable<hal::Result<hal::Done>> call_stop(hal::Instrument& instrument) {
  return detail::await_hal<hal::Done>([&instrument](auto handler) { instrument.async_stop(std::move(handler)); });
}

}  // namespace tachy::app
