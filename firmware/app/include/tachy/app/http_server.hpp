// SPDX-License-Identifier: Apache-2.0
// tachyd's HTTP port (--http): the embedded page (http_routes.hpp) and the
// WebSocket /rpc, which hands each connection to the JSON-RPC Server as a
// Session like any TCP client's. Runs on the daemon's io_context; every
// resource a client can make it spend is bounded (HttpLimits, PROTOCOL.md §2.6).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core/tcp_stream.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/string_body.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <set>
#include <string>

#include "tachy/app/daemon_options.hpp"

namespace tachy::app {

class Server;

struct HttpLimits {
  /// HTTP connections open at once, not counting those upgraded to the
  /// WebSocket (those are the Server's sessions, under its max_clients);
  /// more are closed at once.
  std::size_t max_connections = 64;
  std::size_t max_header_bytes = 8 * 1024;  ///< request line and headers; more → 431
  std::size_t max_body_bytes = 8 * 1024;    ///< a request body; more → 413
  /// A request must arrive whole this soon after the connection opened or
  /// the previous answer went (a slow or silent client is closed).
  std::chrono::seconds request_timeout{10};
};

class HttpServer {
 public:
  HttpServer(boost::asio::any_io_executor executor, Server& rpc, ListenAddress listen, HttpLimits limits);

  /// Binds the listening socket (port 0 picks a free one); throws on failure.
  void bind();
  std::uint16_t port() const;
  /// Accepts connections until stop().
  boost::asio::awaitable<void> run();
  /// Closes the acceptor and every connection not yet upgraded.
  void stop();

 private:
  /// One connection: requests until it closes, fails a limit or upgrades.
  boost::asio::awaitable<void> serve(boost::asio::ip::tcp::socket socket);
  boost::asio::awaitable<void> serve_requests(boost::beast::tcp_stream& stream, const std::string& peer);
  /// Completes the WebSocket handshake and hands the connection to the Server.
  boost::asio::awaitable<void> accept_websocket(boost::beast::tcp_stream& stream,
                                                boost::beast::http::request<boost::beast::http::string_body> request,
                                                const std::string& peer);

  boost::asio::any_io_executor executor_;
  Server& rpc_;
  ListenAddress listen_;
  HttpLimits limits_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::size_t connections_ = 0;
  std::set<boost::beast::tcp_stream*> streams_;  ///< open connections, closed by stop()
  bool stopping_ = false;
};

}  // namespace tachy::app
