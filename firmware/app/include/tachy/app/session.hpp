// SPDX-License-Identifier: Apache-2.0
// One client connection, whichever transport carries it (session_link.hpp:
// lines on TCP, text messages on the WebSocket): reads JSON texts, runs
// requests, writes responses and events through a bounded queue.
//
// Order: requests on one connection run one after another in the order they
// arrived (so a script piping move, then measure, into nc measures where it
// moved). Methods marked `immediate` in the method table (instrument.stop,
// job.cancel, status queries) skip that queue and run at once, so a stop
// pre-empts a move sent before it. Members of a batch run in order. The
// immediate methods that never wait (ping, status queries) and error answers
// run within the read of their line, so such a request is read, answered and
// written in one go; stop and cancel, which may wait for the instrument, run
// as tasks of their own, so the lines after them are read meanwhile.
//
// Answers go to the kernel at once when nothing is queued ahead of them and
// the link can (TCP); the write loop takes over only what the kernel does not
// take.
//
// A client that half-closes (shutdown of its sending side, as `nc -q` does)
// still gets every answer: the connection closes once the requests it sent
// are answered and the answers are written.
#pragma once

#include <array>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <deque>
#include <memory>
#include <optional>
#include <string>

#include "tachy/app/event_bus.hpp"
#include "tachy/app/server.hpp"
#include "tachy/app/session_link.hpp"
#include "tachy/protocol/json_rpc.hpp"

namespace tachy::app {

class Session final : public std::enable_shared_from_this<Session>, public EventSubscriber {
 public:
  Session(std::shared_ptr<SessionLink> link, Server& server, std::uint64_t id);
  ~Session() override;

  void start();
  void close(CloseReason why = CloseReason::going_away);

  std::uint64_t id() const { return id_; }
  std::string peer() const { return peer_; }
  bool authenticated() const { return authenticated_; }
  void set_authenticated() { authenticated_ = true; }
  bool holds_control() const { return server_.controller() == this; }
  Server& server() { return server_; }

  // Subscriptions.
  bool subscribed(Topic topic) const override { return topics_[static_cast<std::size_t>(topic)]; }
  void subscribe(Topic topic, bool on) { topics_[static_cast<std::size_t>(topic)] = on; }
  double angles_rate_hz() const { return angles_rate_hz_; }
  void set_angles_rate_hz(double rate_hz) { angles_rate_hz_ = rate_hz; }
  std::uint64_t dropped_events() const { return dropped_total_; }
  /// Output held for the client: queued lines plus the batch being written
  /// (never more than SessionLimits::max_queued_bytes plus one event.dropped line).
  std::size_t queued_bytes() const { return queued_bytes_; }
  void deliver_event(Topic topic, const std::string& line) override;

  /// Queues a JSON text (a response) for sending; closes the connection when
  /// the client has stopped reading so far that it does not fit.
  void send(std::string line);

 private:
  boost::asio::awaitable<void> read_loop();
  boost::asio::awaitable<void> write_loop();
  boost::asio::awaitable<void> idle_watchdog();
  boost::asio::awaitable<void> request_worker();
  /// Where a request line runs: behind the connection's earlier requests
  /// (request_worker), as a task of its own (immediate methods that may
  /// wait: stop, cancel), or within the read of its line (immediate methods
  /// that never wait, and error answers).
  enum class Dispatch { in_order, own_task, in_read };
  /// Answers or schedules one framed line; returns it when it is to run
  /// within the read (the read loop awaits it before the next line).
  [[nodiscard]] std::optional<protocol::ParsedLine> on_framer_event(protocol::FramerEvent event);
  boost::asio::awaitable<void> handle_parsed(protocol::ParsedLine parsed);
  /// Runs a batch's members in order; the reply is bounded by the output queue.
  boost::asio::awaitable<void> run_batch(const protocol::ParsedLine& parsed);
  Dispatch dispatch_of(const protocol::ParsedLine& parsed) const;
  void close_if_drained();
  /// The serialised response; nullopt for a notification.
  boost::asio::awaitable<std::optional<std::string>> run_request(const protocol::Request& request);
  std::optional<protocol::RpcFailure> admit(const protocol::MethodInfo& info) const;
  void enqueue(std::string line);

  std::shared_ptr<SessionLink> link_;
  Server& server_;
  std::uint64_t id_;
  std::string peer_;
  std::size_t max_text_bytes_;     ///< the line (message) limit when accepted
  std::deque<std::string> queue_;  ///< framed texts
  std::size_t queued_bytes_ = 0;
  bool writing_ = false;  ///< the writer has a batch in flight
  boost::asio::steady_timer write_signal_;
  boost::asio::steady_timer idle_timer_;
  std::chrono::steady_clock::time_point last_received_;
  std::size_t in_flight_ = 0;  ///< requests queued or running
  std::deque<protocol::ParsedLine> pending_;  ///< waiting for the in-order worker
  boost::asio::steady_timer pending_signal_;
  bool input_closed_ = false;
  bool authenticated_ = false;
  bool closed_ = false;
  std::array<bool, kTopicNames.size()> topics_{};
  double angles_rate_hz_ = 0.0;
  std::chrono::steady_clock::time_point last_angles_sent_{};
  std::uint64_t dropped_pending_ = 0;  ///< dropped since the client was last told
  std::uint64_t dropped_total_ = 0;
};

}  // namespace tachy::app
