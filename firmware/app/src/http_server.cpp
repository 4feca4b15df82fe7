// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/http_server.hpp"

#include <fmt/core.h>

#include <array>
#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core/flat_buffer.hpp>
#include <boost/beast/http/empty_body.hpp>
#include <boost/beast/http/read.hpp>
#include <boost/beast/http/span_body.hpp>
#include <boost/beast/http/string_body.hpp>
#include <boost/beast/http/write.hpp>
#include <boost/beast/websocket/rfc6455.hpp>

#include "tachy/app/http_routes.hpp"
#include "tachy/app/log.hpp"
#include "tachy/app/server.hpp"
#include "tachy/app/websocket_link.hpp"

namespace tachy::app {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

namespace {

/// The opening and the closing handshake of a WebSocket each get this long.
constexpr std::chrono::seconds kWebSocketHandshakeLimit{2};
/// After an error answer, what the client still sends is read and dropped
/// this long, so that closing does not reset the connection before the
/// answer is read.
constexpr std::chrono::seconds kLingerLimit{1};

/// Headers every answer carries: the page loads nothing from elsewhere, is
/// never framed by another site, and is revalidated on each load.
template <class Response>
void set_common_headers(Response& response) {
  response.set(http::field::server, "tachyd");
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.set("Content-Security-Policy", "default-src 'self'; connect-src 'self' ws: wss:; frame-ancestors 'none'");
}

/// Writes an error answer that ends the connection.
asio::awaitable<void> write_error(beast::tcp_stream& stream, http::status status, std::string_view text) {
  http::response<http::string_body> response{status, 11};
  set_common_headers(response);
  response.set(http::field::content_type, "text/plain; charset=utf-8");
  response.keep_alive(false);
  response.body() = std::string(text) + "\n";
  response.prepare_payload();
  stream.expires_after(kLingerLimit);
  co_await http::async_write(stream, response, asio::as_tuple(asio::use_awaitable));
}

/// Shuts the sending side, drops what the client still sends (briefly), closes.
asio::awaitable<void> linger_and_close(beast::tcp_stream& stream) {
  boost::system::error_code ignored;
  stream.socket().shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
  stream.expires_after(kLingerLimit);
  std::array<char, 4096> discard{};
  for (;;) {
    auto [ec, n] = co_await stream.async_read_some(asio::buffer(discard), asio::as_tuple(asio::use_awaitable));
    (void)n;
    if (ec) break;
  }
  stream.socket().close(ignored);
}

std::string peer_of(const asio::ip::tcp::socket& socket) {
  boost::system::error_code ec;
  const auto endpoint = socket.remote_endpoint(ec);
  return ec ? std::string{"?"} : fmt::format("{}:{}", endpoint.address().to_string(), endpoint.port());
}

}  // namespace

HttpServer::HttpServer(asio::any_io_executor executor, Server& rpc, ListenAddress listen, HttpLimits limits)
    : executor_(executor), rpc_(rpc), listen_(std::move(listen)), limits_(limits), acceptor_(executor) {}

void HttpServer::bind() { listen_on(acceptor_, listen_); }

std::uint16_t HttpServer::port() const { return acceptor_.local_endpoint().port(); }

asio::awaitable<void> HttpServer::run() {
  while (!stopping_) {
    auto [ec, socket] = co_await acceptor_.async_accept(asio::as_tuple(asio::use_awaitable));
    if (ec) {
      if (stopping_ || ec == asio::error::operation_aborted) co_return;
      log_warning("HTTP accept failed: {}", ec.message());
      continue;
    }
    boost::system::error_code ignored;
    if (connections_ >= limits_.max_connections) {
      socket.close(ignored);
      continue;
    }
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    ++connections_;
    asio::co_spawn(executor_, serve(std::move(socket)), asio::detached);
  }
}

void HttpServer::stop() {
  stopping_ = true;
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  for (auto* stream : streams_) stream->socket().close(ignored);
}

// The bookkeeping is done here, after the awaits, not by a guard object: a
// coroutine frame destroyed unresumed at exit must not touch the server.
asio::awaitable<void> HttpServer::serve(asio::ip::tcp::socket socket) {
  const std::string peer = peer_of(socket);
  beast::tcp_stream stream(std::move(socket));
  streams_.insert(&stream);
  try {
    co_await serve_requests(stream, peer);
  } catch (const std::exception& error) {
    log_error("HTTP client {}: {}", peer, error.what());
  }
  streams_.erase(&stream);
  --connections_;
}

// The connection leaves the HTTP server's count only once the Server has
// it as a session (or refused it), so a flood of upgrades stays bounded by
// HttpLimits::max_connections.
asio::awaitable<void> HttpServer::accept_websocket(beast::tcp_stream& stream, http::request<http::string_body> request,
                                                   const std::string& peer) {
  streams_.erase(&stream);  // closed by the session from now on
  stream.expires_never();   // the WebSocket keeps its own time
  WebSocketLink::Stream ws(std::move(stream));
  websocket::stream_base::timeout timeouts{};
  timeouts.handshake_timeout = kWebSocketHandshakeLimit;
  timeouts.idle_timeout = websocket::stream_base::none();  // the Session's idle timeout rules
  timeouts.keep_alive_pings = false;
  ws.set_option(timeouts);
  ws.read_message_max(rpc_.config().limits.max_line_bytes);
  ws.auto_fragment(false);
  auto [ec] = co_await ws.async_accept(request, asio::as_tuple(asio::use_awaitable));
  if (ec) co_return;
  if (!rpc_.has_room()) {
    // The TCP port's refusal, then the close code that says "later".
    const std::string text = rpc_.too_many_clients_text();
    ws.text(true);
    auto [write_ec, written] = co_await ws.async_write(asio::buffer(text), asio::as_tuple(asio::use_awaitable));
    (void)written;
    if (!write_ec) {
      co_await ws.async_close(close_code_of(CloseReason::try_again_later), asio::as_tuple(asio::use_awaitable));
    }
    co_return;
  }
  rpc_.adopt(std::make_shared<WebSocketLink>(std::move(ws), peer));
}

asio::awaitable<void> HttpServer::serve_requests(beast::tcp_stream& stream, const std::string& peer) {
  beast::flat_buffer buffer;
  while (!stopping_) {
    http::request_parser<http::string_body> parser;
    parser.header_limit(static_cast<std::uint32_t>(limits_.max_header_bytes));
    parser.body_limit(limits_.max_body_bytes);
    stream.expires_after(limits_.request_timeout);
    auto [ec, n] = co_await http::async_read(stream, buffer, parser, asio::as_tuple(asio::use_awaitable));
    (void)n;
    if (ec == http::error::header_limit) {
      co_await write_error(stream, http::status::request_header_fields_too_large,
                           fmt::format("the request line and headers may hold {} bytes", limits_.max_header_bytes));
    } else if (ec == http::error::body_limit) {
      co_await write_error(stream, http::status::payload_too_large,
                           fmt::format("a request body may hold {} bytes", limits_.max_body_bytes));
    } else if (ec == http::error::end_of_stream || ec == beast::error::timeout || ec == asio::error::eof ||
               ec == asio::error::operation_aborted || ec == asio::error::connection_reset) {
      break;  // gone, silent too long, or the daemon stops: nothing to answer
    } else if (ec) {
      co_await write_error(stream, http::status::bad_request, "not an HTTP/1.1 request: " + ec.message());
    }
    if (ec) {
      co_await linger_and_close(stream);
      co_return;
    }
    auto request = parser.release();
    if (websocket::is_upgrade(request)) {
      if (path_of(request.target()) != kRpcPath) {
        co_await write_error(stream, http::status::not_found, "the WebSocket is at /rpc");
        co_await linger_and_close(stream);
        co_return;
      }
      if (!origin_allowed(request[http::field::origin], request[http::field::host])) {
        co_await write_error(stream, http::status::forbidden,
                             "a page may open /rpc only when this daemon served it (Origin must be http://Host)");
        co_await linger_and_close(stream);
        co_return;
      }
      co_await accept_websocket(stream, std::move(request), peer);
      co_return;
    }
    const HttpAnswer answer =
        answer_request(request.method_string(), request.target(), request[http::field::if_none_match], web_assets());
    http::response<http::span_body<const char>> response{static_cast<http::status>(answer.status), request.version()};
    set_common_headers(response);
    response.set(http::field::content_type, answer.content_type);
    if (!answer.etag.empty()) response.set(http::field::etag, answer.etag);
    if (answer.allow_get_head) response.set(http::field::allow, "GET, HEAD");
    response.body() = std::span<const char>(answer.body.data(), answer.body.size());
    response.prepare_payload();
    if (request.method() == http::verb::head) response.body() = {};
    response.keep_alive(request.keep_alive());
    stream.expires_after(limits_.request_timeout);
    auto [write_ec, written] = co_await http::async_write(stream, response, asio::as_tuple(asio::use_awaitable));
    (void)written;
    if (write_ec) break;
    if (!response.keep_alive()) {
      co_await linger_and_close(stream);
      co_return;
    }
  }
  boost::system::error_code ignored;
  stream.socket().close(ignored);
  co_return;
}

}  // namespace tachy::app
