// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/server.hpp"

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/ip/address.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

#include "tachy/app/log.hpp"
#include "tachy/app/session.hpp"

namespace tachy::app {

namespace asio = boost::asio;

Server::Server(asio::any_io_executor executor, EventBus& events, ServerConfig config)
    : executor_(executor), events_(events), config_(std::move(config)), acceptor_(executor) {}

Server::~Server() { stop(); }

void Server::bind() {
  const auto address = asio::ip::make_address(config_.listen.host);
  const asio::ip::tcp::endpoint endpoint(address, config_.listen.port);
  acceptor_.open(endpoint.protocol());
  acceptor_.set_option(asio::ip::tcp::acceptor::reuse_address(true));
  acceptor_.bind(endpoint);
  acceptor_.listen(asio::socket_base::max_listen_connections);
}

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
    if (sessions_.size() >= config_.max_clients) {
      const std::string line =
          protocol::serialise(protocol::make_error(
              nullptr, protocol::AppError::too_many_clients,
              "at most " + std::to_string(config_.max_clients) + " clients may connect at once")) +
          "\n";
      // Best effort: the socket buffer of a fresh connection takes one line.
      asio::write(socket, asio::buffer(line), ignored);
      socket.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
      socket.close(ignored);
      continue;
    }
    auto session = std::make_shared<Session>(std::move(socket), *this, next_session_id_++);
    sessions_.insert(session);
    session->start();
  }
}

void Server::stop() {
  stopping_ = true;
  boost::system::error_code ignored;
  acceptor_.close(ignored);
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
