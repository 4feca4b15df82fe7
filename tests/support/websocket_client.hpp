// SPDX-License-Identifier: Apache-2.0
// A blocking WebSocket client for system tests (Boost.Beast): connects to
// tachyd's HTTP port, upgrades at /rpc and sends and reads messages with a
// timeout each. A read that times out leaves the client unusable (its
// operation is cancelled), so a test reads with a timeout only what it
// expects, or last.
#pragma once

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/buffers_to_string.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/websocket/stream.hpp>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace tachy::testing {

class WebSocketClient {
 public:
  /// Connects and upgrades; nullptr when either fails. `origin` is sent as
  /// the Origin header when not empty; `refusal` receives the HTTP status
  /// of a refused upgrade.
  static std::unique_ptr<WebSocketClient> open(std::uint16_t port, const std::string& origin = {},
                                               unsigned* refusal = nullptr) {
    std::unique_ptr<WebSocketClient> client(new WebSocketClient());
    boost::system::error_code ec;
    const boost::asio::ip::tcp::endpoint endpoint(boost::asio::ip::make_address("127.0.0.1"), port);
    client->ws_.next_layer().connect(endpoint, ec);
    if (ec) return nullptr;
    client->ws_.set_option(
        boost::beast::websocket::stream_base::decorator([origin](boost::beast::websocket::request_type& request) {
          if (!origin.empty()) request.set(boost::beast::http::field::origin, origin);
        }));
    boost::beast::websocket::response_type response;
    client->ws_.handshake(response, "127.0.0.1:" + std::to_string(port), "/rpc", ec);
    if (ec) {
      if (refusal != nullptr) *refusal = response.result_int();
      return nullptr;
    }
    return client;
  }

  /// Sends one text (or binary) message; false when the connection is gone.
  bool send(std::string_view text, bool binary = false) {
    ws_.binary(binary);
    boost::system::error_code ec;
    ws_.write(boost::asio::buffer(text.data(), text.size()), ec);
    return !ec;
  }

  enum class Status { message, timeout, closed };
  struct Read {
    Status status;
    std::string text;         ///< the message
    unsigned close_code = 0;  ///< the daemon's close code when closed (0: none given)
  };

  /// The next message, or how the connection ended, within `timeout`.
  Read read(std::chrono::milliseconds timeout) {
    bool done = false;
    boost::system::error_code result;
    ws_.async_read(buffer_, [&](const boost::system::error_code& ec, std::size_t) {
      done = true;
      result = ec;
    });
    io_.restart();
    io_.run_for(timeout);
    if (!done) {
      boost::system::error_code ignored;
      ws_.next_layer().cancel(ignored);
      io_.restart();
      io_.run();
      return {Status::timeout, {}, 0};
    }
    if (result) return {Status::closed, {}, static_cast<unsigned>(ws_.reason().code)};
    std::string text = boost::beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    return {Status::message, std::move(text), 0};
  }

  /// Sets the socket's receive buffer (a small one makes the daemon's queue
  /// absorb a client that does not read).
  void set_receive_buffer(int bytes) {
    boost::system::error_code ignored;
    ws_.next_layer().set_option(boost::asio::socket_base::receive_buffer_size(bytes), ignored);
  }

 private:
  WebSocketClient() : ws_(io_) {}

  boost::asio::io_context io_;
  boost::beast::websocket::stream<boost::asio::ip::tcp::socket> ws_;
  boost::beast::flat_buffer buffer_;
};

}  // namespace tachy::testing
