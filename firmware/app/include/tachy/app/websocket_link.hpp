// SPDX-License-Identifier: Apache-2.0
// The HTTP port's WebSocket (/rpc) as a Session's link: one JSON text per
// text message, in both directions (PROTOCOL.md §2.6). Beast enforces the
// message size (read_message_max, set by the HTTP server to the line limit)
// and the UTF-8 of text messages, closing with 1009 and 1007; a binary
// message is closed with 1003 here.
#pragma once

#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <memory>

#include "tachy/app/session_link.hpp"

namespace tachy::app {

class WebSocketLink final : public SessionLink, public std::enable_shared_from_this<WebSocketLink> {
 public:
  using Stream = boost::beast::websocket::stream<boost::beast::tcp_stream>;

  /// `stream` has completed its opening handshake.
  WebSocketLink(Stream stream, std::string peer);

  boost::asio::any_io_executor executor() override { return ws_.get_executor(); }
  std::string peer() const override { return peer_; }
  boost::asio::awaitable<ReadStatus> read(std::vector<protocol::FramerEvent>& texts) override;
  void frame(std::string& /*text: a message needs no delimiter*/) const override {}
  /// Beast writes only asynchronously: everything goes through write().
  bool write_now(std::string& /*framed*/) override { return false; }
  boost::asio::awaitable<std::pair<boost::system::error_code, std::size_t>> write(
      std::deque<std::string>& queue) override;
  void close(CloseReason why) override;

 private:
  void close_socket();

  Stream ws_;
  std::string peer_;
  boost::beast::flat_buffer buffer_;
  bool writing_ = false;
  bool closing_ = false;
};

/// The close code the daemon sends for `why` (RFC 6455 §7.4.1).
boost::beast::websocket::close_code close_code_of(CloseReason why);

}  // namespace tachy::app
