// SPDX-License-Identifier: Apache-2.0
// What a Session reads its requests from and writes its answers to: the one
// difference between the JSON-RPC transports. The TCP port frames one JSON
// text per line (tcp_link.hpp); the HTTP port's WebSocket carries one JSON
// text per text message (websocket_link.hpp). Everything else — auth, the
// control lease, the limits, the dispatch — is the Session's, shared by both.
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/system/error_code.hpp>
#include <cstddef>
#include <deque>
#include <string>
#include <utility>
#include <vector>

#include "tachy/protocol/line_framer.hpp"

namespace tachy::app {

/// Why the daemon ends a connection; a WebSocket tells the client by its
/// close code (PROTOCOL.md §2.6), TCP only closes.
enum class CloseReason {
  going_away,        ///< the daemon stops, or the idle timeout passed
  not_reading,       ///< the client stopped reading its answers
  unsupported_data,  ///< a binary WebSocket message
  try_again_later,   ///< too many clients
};

enum class ReadStatus {
  input,   ///< texts were appended (perhaps none yet: a partial line)
  ended,   ///< the client sends nothing more; texts may hold its last one
  failed,  ///< the connection is broken or the client broke the framing: close
};

class SessionLink {
 public:
  virtual ~SessionLink() = default;

  virtual boost::asio::any_io_executor executor() = 0;
  /// "address:port" of the client, for the log.
  virtual std::string peer() const = 0;
  /// Waits for input and appends the JSON texts it completes to `texts`
  /// (LineTooLong for an over-long TCP line).
  virtual boost::asio::awaitable<ReadStatus> read(std::vector<protocol::FramerEvent>& texts) = 0;
  /// Turns one serialised JSON text into what the queue holds for it (TCP
  /// appends the newline).
  virtual void frame(std::string& text) const = 0;
  /// Writes a framed text at once when the link can do so without waiting;
  /// true when all of it went, else `framed` keeps what is left to queue.
  virtual bool write_now(std::string& framed) = 0;
  /// Writes from the front of `queue` what one write takes (TCP up to 64
  /// lines together, WebSocket one message), removing it; the bytes taken,
  /// counted once the write has finished.
  virtual boost::asio::awaitable<std::pair<boost::system::error_code, std::size_t>> write(
      std::deque<std::string>& queue) = 0;
  /// Ends the connection (idempotent); pending reads and writes fail.
  virtual void close(CloseReason why) = 0;
};

}  // namespace tachy::app
