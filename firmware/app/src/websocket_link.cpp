// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/websocket_link.hpp"

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <chrono>

namespace tachy::app {

namespace asio = boost::asio;
namespace websocket = boost::beast::websocket;

namespace {
/// How long the closing handshake may take before the socket is closed anyway.
constexpr std::chrono::seconds kCloseHandshakeLimit{2};
}  // namespace

websocket::close_code close_code_of(CloseReason why) {
  switch (why) {
    case CloseReason::going_away: return websocket::close_code::going_away;
    case CloseReason::not_reading: return websocket::close_code::policy_error;
    case CloseReason::unsupported_data: return websocket::close_code::unknown_data;
    case CloseReason::try_again_later: return websocket::close_code::try_again_later;
  }
  return websocket::close_code::going_away;
}

WebSocketLink::WebSocketLink(Stream stream, std::string peer) : ws_(std::move(stream)), peer_(std::move(peer)) {}

asio::awaitable<ReadStatus> WebSocketLink::read(std::vector<protocol::FramerEvent>& texts) {
  auto [ec, n] = co_await ws_.async_read(buffer_, asio::as_tuple(asio::use_awaitable));
  (void)n;
  // A close from the client (closed) or one Beast sent for a broken rule
  // (message_too_big, bad UTF-8, a protocol error): nothing more can be
  // answered either way.
  if (ec) co_return ec == websocket::error::closed ? ReadStatus::ended : ReadStatus::failed;
  if (!ws_.got_text()) {
    close(CloseReason::unsupported_data);
    co_return ReadStatus::failed;
  }
  texts.emplace_back(boost::beast::buffers_to_string(buffer_.data()));
  buffer_.consume(buffer_.size());
  co_return ReadStatus::input;
}

asio::awaitable<std::pair<boost::system::error_code, std::size_t>> WebSocketLink::write(
    std::deque<std::string>& queue) {
  std::string message = std::move(queue.front());
  queue.pop_front();
  writing_ = true;
  ws_.text(true);
  auto [ec, written] = co_await ws_.async_write(asio::buffer(message), asio::as_tuple(asio::use_awaitable));
  (void)written;
  writing_ = false;
  co_return std::pair{ec, message.size()};
}

void WebSocketLink::close(CloseReason why) {
  if (closing_) return;
  closing_ = true;
  // A close frame cannot overtake a message being written, which a client
  // that does not read never lets through: such a connection, and one Beast
  // has already closed, is simply cut.
  if (!ws_.is_open() || writing_) {
    close_socket();
    return;
  }
  auto self = shared_from_this();
  asio::co_spawn(
      ws_.get_executor(),
      [self, why]() -> asio::awaitable<void> {
        asio::steady_timer limit(self->ws_.get_executor(), kCloseHandshakeLimit);
        limit.async_wait([self](const boost::system::error_code& ec) {
          if (!ec) self->close_socket();
        });
        co_await self->ws_.async_close(close_code_of(why), asio::as_tuple(asio::use_awaitable));
        limit.cancel();
        self->close_socket();
      },
      asio::detached);
}

void WebSocketLink::close_socket() {
  auto& socket = boost::beast::get_lowest_layer(ws_).socket();
  boost::system::error_code ignored;
  socket.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

}  // namespace tachy::app
