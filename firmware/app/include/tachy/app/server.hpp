// SPDX-License-Identifier: Apache-2.0
// The JSON-RPC 2.0 server over TCP: one JSON text per line, on the daemon's
// single io_context. Every resource a client can make the daemon spend is
// bounded (limits below, all documented in PROTOCOL.md).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <string>

#include "tachy/app/daemon_options.hpp"
#include "tachy/app/event_bus.hpp"
#include "tachy/protocol/json_rpc.hpp"
#include "tachy/protocol/method_registry.hpp"

namespace tachy::app {

class Session;
class SessionLink;

struct SessionLimits {
  std::size_t max_line_bytes = 64 * 1024;  ///< longer lines answer line_too_long
  /// Bytes queued for a client that does not read. Events beyond half of it
  /// are dropped (and counted); a response that does not fit closes the
  /// connection, since the client no longer reads its answers.
  std::size_t max_queued_bytes = 4 * 1024 * 1024;
  std::size_t max_requests_in_flight = 32;  ///< per connection; more answer too_many_requests
  std::chrono::seconds idle_timeout{300};   ///< no bytes received → closed (subscribers exempt)
  /// SO_SNDBUF of each connection; 0 keeps the kernel's (auto-tuned) size. A
  /// small value makes the daemon's own queue, not the kernel, absorb a slow
  /// reader (tests of event dropping; controllers short of memory).
  int socket_send_buffer_bytes = 0;
};

struct ServerConfig {
  ListenAddress listen;
  std::size_t max_clients = 64;  ///< more connections are told too_many_clients and closed
  SessionLimits limits;
  /// When set, every connection must system.auth with this token first.
  std::optional<std::string> token;
};

/// Applies tachyd's --idle-timeout and --max-clients (unset ones keep the
/// defaults above) to `config`.
void apply_connection_options(const DaemonOptions& options, ServerConfig& config);

/// Opens, binds and listens `acceptor` on `address` (port 0 picks a free
/// one); throws on failure.
void listen_on(boost::asio::ip::tcp::acceptor& acceptor, const ListenAddress& address);

using MethodTable = protocol::MethodRegistry<Session, boost::asio::awaitable<protocol::Outcome>>;

class Server {
 public:
  Server(boost::asio::any_io_executor executor, EventBus& events, ServerConfig config);
  ~Server();

  MethodTable& methods() { return methods_; }
  const ServerConfig& config() const { return config_; }
  /// Changes the limits (tests use small ones). Call before clients connect:
  /// a session's line limit is fixed when it is accepted.
  void set_limits(const SessionLimits& limits) { config_.limits = limits; }
  void set_max_clients(std::size_t max_clients) { config_.max_clients = max_clients; }
  EventBus& events() { return events_; }

  /// Binds the listening socket (port 0 picks a free one); throws on failure.
  void bind();
  /// The bound port (after bind()).
  std::uint16_t port() const;
  /// Accepts clients until stop().
  boost::asio::awaitable<void> run();
  /// Whether another session may start (fewer than max_clients are open).
  bool has_room() const { return !stopping_ && sessions_.size() < config_.max_clients; }
  /// Starts a session on a connection another transport accepted (the
  /// WebSocket of the HTTP port); the caller checked has_room().
  void adopt(std::shared_ptr<SessionLink> link);
  /// The error a connection beyond max_clients is told, serialised.
  std::string too_many_clients_text() const;
  /// Closes the acceptor and every connection.
  void stop();

  // Control: one controlling session at a time.
  bool acquire_control(Session& session);
  void release_control(Session& session);
  const Session* controller() const { return controller_; }

  /// Called by sessions when they close.
  void on_session_closed(Session& session);
  /// Connections being turned away (too_many_clients) right now.
  std::size_t rejecting() const { return rejecting_; }
  /// Called when a session's subscriptions change (e.g. the angles rate).
  std::function<void()> on_subscriptions_changed;
  const std::set<std::shared_ptr<Session>>& sessions() const { return sessions_; }
  bool stopping() const { return stopping_; }

 private:
  boost::asio::any_io_executor executor_;
  EventBus& events_;
  ServerConfig config_;
  MethodTable methods_;
  boost::asio::ip::tcp::acceptor acceptor_;
  std::set<std::shared_ptr<Session>> sessions_;
  Session* controller_ = nullptr;
  std::uint64_t next_session_id_ = 1;
  bool stopping_ = false;
  std::size_t rejecting_ = 0;
  /// The sockets reject() is draining, closed by stop().
  std::set<boost::asio::ip::tcp::socket*> rejected_sockets_;
  /// Refused connections told why at once; beyond this many, further ones
  /// are closed without a word so a connection flood cannot pin descriptors.
  static constexpr std::size_t kMaxRejecting = 16;

  /// Tells a connection beyond max_clients why and closes it (see server.cpp).
  boost::asio::awaitable<void> reject(boost::asio::ip::tcp::socket socket);
};

}  // namespace tachy::app
