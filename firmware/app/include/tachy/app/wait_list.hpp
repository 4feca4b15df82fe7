// SPDX-License-Identifier: Apache-2.0
// Coroutines waiting for one thing to happen (a stop, a stream reading, a
// client's reading of the angles), all woken together by notify_all().
//
// One timer that never expires: each waiter is an async_wait on it, and
// notify_all() cancels them all at once. A waiter that starts waiting after
// a notify_all() waits for the next one. (A timer per waiter, made with
// make_shared and kept in a vector, cost 1.1k instructions per
// instrument.angles call that met a reading in flight, callgrind.)
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/as_tuple.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/system/error_code.hpp>
#include <tuple>

namespace tachy::app {

class WaitList {
 public:
  explicit WaitList(const boost::asio::any_io_executor& executor)
      : timer_(executor, boost::asio::steady_timer::time_point::max()) {}

  /// Completes after the next notify_all(), or when the list is destroyed
  /// (the error code says which; callers need not look). Touches nothing of
  /// the list once woken, so the owner may be gone by then; callers check
  /// their own liveness after it. The timer's own awaitable, not a coroutine
  /// around it: one frame less per waiter.
  boost::asio::awaitable<std::tuple<boost::system::error_code>> wait() {
    return timer_.async_wait(boost::asio::as_tuple(boost::asio::use_awaitable));
  }

  void notify_all() { timer_.cancel(); }

 private:
  boost::asio::steady_timer timer_;
};

}  // namespace tachy::app
