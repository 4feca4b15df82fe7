// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/server.hpp"

#include <array>
#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

#include "tachy/app/log.hpp"
#include "tachy/app/session.hpp"
#include "tachy/app/tcp_link.hpp"

namespace tachy::app {

namespace asio = boost::asio;

void apply_connection_options(const DaemonOptions& options, ServerConfig& config) {
  if (options.idle_timeout_s) config.limits.idle_timeout = std::chrono::seconds(*options.idle_timeout_s);
  if (options.max_clients) config.max_clients = *options.max_clients;
}

Server::Server(asio::any_io_executor executor, EventBus& events, ServerConfig config)
    : executor_(executor), events_(events), config_(std::move(config)), acceptor_(executor) {}

Server::~Server() { stop(); }

void listen_on(asio::ip::tcp::acceptor& acceptor, const ListenAddress& address) {
  const asio::ip::tcp::endpoint endpoint(asio::ip::make_address(address.host), address.port);
  acceptor.open(endpoint.protocol());
  acceptor.set_option(asio::ip::tcp::acceptor::reuse_address(true));
  acceptor.bind(endpoint);
  acceptor.listen(asio::socket_base::max_listen_connections);
}

void Server::bind() { listen_on(acceptor_, config_.listen); }

std::uint16_t Server::port() const { return acceptor_.local_endpoint().port(); }

asio::awaitable<void> Server::run() {
  while (!stopping_) {
    auto [ec, socket] = co_await acceptor_.async_accept(asio::as_tuple(asio::use_awaitable));
    if (ec) {
      if (stopping_ || ec == asio::error::operation_aborted) co_return;
      // Out of file descriptors and the like: log and keep serving the
      // clients we have.
      log_warning("accept failed: {}", ec.message());
      continue;
    }
    boost::system::error_code ignored;
    socket.set_option(asio::ip::tcp::no_delay(true), ignored);
    if (config_.limits.socket_send_buffer_bytes > 0) {
      socket.set_option(asio::socket_base::send_buffer_size(config_.limits.socket_send_buffer_bytes), ignored);
    }
    if (sessions_.size() >= config_.max_clients) {
      if (rejecting_ >= kMaxRejecting) {
        socket.close(ignored);
        continue;
      }
      ++rejecting_;
      asio::co_spawn(executor_, reject(std::move(socket)), asio::detached);
      continue;
    }
    adopt(std::make_shared<TcpLink>(std::move(socket), config_.limits.max_line_bytes));
  }
}

void Server::adopt(std::shared_ptr<SessionLink> link) {
  auto session = std::make_shared<Session>(std::move(link), *this, next_session_id_++);
  sessions_.insert(session);
  session->start();
}

std::string Server::too_many_clients_text() const {
  return protocol::serialise(
      protocol::make_error(nullptr, protocol::AppError::too_many_clients,
                           "at most " + std::to_string(config_.max_clients) + " clients may connect at once"));
}

// The refusal is written, the sending side shut down, and whatever the client
// sent meanwhile read and discarded until it closes (or 2 s pass): closing a
// socket with unread input sends a TCP reset, which can destroy the refusal
// before the client has read it.
asio::awaitable<void> Server::reject(asio::ip::tcp::socket socket) {
  const std::string line = too_many_clients_text() + "\n";
  boost::system::error_code ignored;
  rejected_sockets_.insert(&socket);
  asio::steady_timer deadline(executor_, std::chrono::seconds(2));
  deadline.async_wait([&socket](const boost::system::error_code& ec) {
    if (!ec) {
      boost::system::error_code ignored_inner;
      socket.close(ignored_inner);
    }
  });
  auto [write_ec, written] = co_await asio::async_write(socket, asio::buffer(line), asio::as_tuple(asio::use_awaitable));
  (void)written;
  if (!write_ec) {
    socket.shutdown(asio::ip::tcp::socket::shutdown_send, ignored);
    std::array<char, 4096> discard{};
    while (!stopping_) {
      auto [ec, n] = co_await socket.async_read_some(asio::buffer(discard), asio::as_tuple(asio::use_awaitable));
      (void)n;
      if (ec) break;
    }
  }
  deadline.cancel();
  socket.close(ignored);
  rejected_sockets_.erase(&socket);
  --rejecting_;
}

void Server::stop() {
  stopping_ = true;
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  for (auto* socket : rejected_sockets_) socket->close(ignored);
  const auto sessions = sessions_;
  for (const auto& session : sessions) session->close();
}

bool Server::acquire_control(Session& session) {
  if (controller_ != nullptr && controller_ != &session) return false;
  controller_ = &session;
  return true;
}

void Server::release_control(Session& session) {
  if (controller_ == &session) controller_ = nullptr;
}

void Server::on_session_closed(Session& session) {
  release_control(session);
  for (auto it = sessions_.begin(); it != sessions_.end(); ++it) {
    if (it->get() == &session) {
      // Keep the session alive until its coroutines have unwound: they hold
      // their own shared_ptr, so erasing ours is safe.
      sessions_.erase(it);
      break;
    }
  }
  if (on_subscriptions_changed) on_subscriptions_changed();
}

}  // namespace tachy::app
