// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/session.hpp"

#include <fmt/core.h>

#include <array>
#include <boost/asio/as_tuple.hpp>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/use_awaitable.hpp>

#include "tachy/app/log.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using protocol::AppError;
using protocol::RpcFailure;

Session::Session(std::shared_ptr<SessionLink> link, Server& server, std::uint64_t id)
    : link_(std::move(link)),
      server_(server),
      id_(id),
      peer_(link_->peer()),
      max_text_bytes_(server.config().limits.max_line_bytes),
      write_signal_(link_->executor(), asio::steady_timer::time_point::max()),
      idle_timer_(link_->executor()),
      last_received_(std::chrono::steady_clock::now()),
      pending_signal_(link_->executor(), asio::steady_timer::time_point::max()) {
  authenticated_ = !server.config().token.has_value();
}

Session::~Session() = default;

void Session::start() {
  server_.events().add(this);
  auto self = shared_from_this();
  asio::co_spawn(
      link_->executor(), [self]() { return self->read_loop(); }, asio::detached);
  asio::co_spawn(
      link_->executor(), [self]() { return self->write_loop(); }, asio::detached);
  asio::co_spawn(
      link_->executor(), [self]() { return self->idle_watchdog(); }, asio::detached);
  asio::co_spawn(
      link_->executor(), [self]() { return self->request_worker(); }, asio::detached);
}

void Session::close(CloseReason why) {
  if (closed_) return;
  closed_ = true;
  server_.events().remove(this);
  link_->close(why);
  write_signal_.cancel();
  pending_signal_.cancel();
  idle_timer_.cancel();
  server_.on_session_closed(*this);
}

void Session::enqueue(std::string line) {
  link_->frame(line);
  // Nothing is ahead of this text, so it may go to the kernel at once; what
  // the kernel does not take goes to the writer.
  if (!writing_ && queue_.empty() && link_->write_now(line)) return;
  queued_bytes_ += line.size();
  queue_.push_back(std::move(line));
  write_signal_.cancel_one();
}

void Session::send(std::string line) {
  if (closed_) return;
  if (queued_bytes_ + line.size() + 1 > server_.config().limits.max_queued_bytes) {
    log_warning("client {} does not read its responses ({} bytes queued): closing", peer_, queued_bytes_);
    close(CloseReason::not_reading);
    return;
  }
  enqueue(std::move(line));
}

void Session::deliver_event(Topic topic, const std::string& line) {
  if (closed_) return;
  if (topic == Topic::angles && angles_rate_hz_ > 0.0) {
    // Each subscriber gets the stream at its own rate (the producer runs at
    // the highest rate anyone asked for).
    const auto now = std::chrono::steady_clock::now();
    const auto interval = std::chrono::duration<double>(1.0 / angles_rate_hz_);
    if (now - last_angles_sent_ < interval * 0.9) return;
    last_angles_sent_ = now;
  }
  // Events may use half of the queue, so responses always find room.
  const std::size_t event_budget = server_.config().limits.max_queued_bytes / 2;
  if (queued_bytes_ + line.size() + 1 > event_budget) {
    ++dropped_pending_;
    ++dropped_total_;
    return;
  }
  if (dropped_pending_ > 0) {
    enqueue(protocol::serialise(protocol::make_notification(
        "event.dropped", {{"count", dropped_pending_}, {"total", dropped_total_}})));
    dropped_pending_ = 0;
  }
  enqueue(line);
}

asio::awaitable<void> Session::write_loop() {
  auto self = shared_from_this();
  while (!closed_) {
    if (queue_.empty()) {
      close_if_drained();
      if (closed_) co_return;
      // The signal never expires (constructed so): cancel_one() wakes it.
      co_await write_signal_.async_wait(asio::as_tuple(asio::use_awaitable));
      continue;
    }
    // What one write takes stays counted in queued_bytes_ until the kernel
    // took it, so the limit bounds everything this session holds, not only
    // the queue.
    writing_ = true;
    auto [ec, taken] = co_await link_->write(queue_);
    writing_ = false;
    queued_bytes_ -= taken;
    if (ec) {
      close();
      co_return;
    }
  }
}

asio::awaitable<void> Session::idle_watchdog() {
  auto self = shared_from_this();
  const auto timeout = server_.config().limits.idle_timeout;
  while (!closed_) {
    idle_timer_.expires_at(last_received_ + timeout);
    auto [ec] = co_await idle_timer_.async_wait(asio::as_tuple(asio::use_awaitable));
    if (closed_) co_return;
    if (ec && ec != asio::error::operation_aborted) co_return;
    const bool subscriber = std::any_of(topics_.begin(), topics_.end(), [](bool on) { return on; });
    if (!subscriber && in_flight_ == 0 && std::chrono::steady_clock::now() >= last_received_ + timeout) {
      log_info("client {} idle for {} s: closing", peer_, timeout.count());
      close();
      co_return;
    }
    if (subscriber || in_flight_ > 0) last_received_ = std::chrono::steady_clock::now();
  }
}

// Read, handle, write: each read takes what the link completes (the lines of
// up to 16 KiB on TCP, one message on the WebSocket), and each text is
// answered or scheduled before the next read. The limits are the link's
// (text size), the in-flight count (pipelining) and the output queue (slow
// readers).
asio::awaitable<void> Session::read_loop() {
  auto self = shared_from_this();
  std::vector<protocol::FramerEvent> events;
  while (!closed_) {
    events.clear();
    const ReadStatus status = co_await link_->read(events);
    if (closed_) co_return;
    if (status == ReadStatus::failed) {
      close();
      co_return;
    }
    last_received_ = std::chrono::steady_clock::now();
    for (auto& event : events) {
      if (auto now = on_framer_event(std::move(event))) co_await handle_parsed(std::move(*now));
      if (closed_) co_return;
    }
    if (status == ReadStatus::ended) {
      // The client will send nothing more; answer what it sent, then close.
      input_closed_ = true;
      close_if_drained();
      co_return;
    }
  }
}

std::optional<protocol::ParsedLine> Session::on_framer_event(protocol::FramerEvent event) {
  if (auto* too_long = std::get_if<protocol::LineTooLong>(&event)) {
    send(protocol::serialise(protocol::make_line_too_long(max_text_bytes_, too_long->discarded_bytes)));
    return std::nullopt;
  }
  protocol::ParsedLine parsed = protocol::parse_line(std::get<std::string>(event));
  if (!parsed.batch && std::holds_alternative<protocol::Rejection>(parsed.items.front())) {
    // Not a request (parse error, invalid request): answered at once, never
    // counted as in flight, so garbage cannot crowd out real requests and
    // every bad line is answered, however many there are (the output queue
    // bounds what a client that does not read can cost).
    send(protocol::serialise(std::get<protocol::Rejection>(parsed.items.front()).response));
    return std::nullopt;
  }
  if (in_flight_ >= server_.config().limits.max_requests_in_flight) {
    // Refuse each request of the line with its own id; notifications get no
    // answer, as JSON-RPC demands; invalid batch members get their error.
    std::vector<nlohmann::json> refusals;
    for (const auto& item : parsed.items) {
      if (const auto* rejection = std::get_if<protocol::Rejection>(&item)) {
        refusals.push_back(rejection->response);
        continue;
      }
      const auto* request = std::get_if<protocol::Request>(&item);
      if (request->is_notification()) continue;
      refusals.push_back(protocol::make_error(
          *request->id, AppError::too_many_requests,
          fmt::format("at most {} requests may be in flight on one connection; wait for answers",
                      server_.config().limits.max_requests_in_flight)));
    }
    if (auto reply = protocol::assemble_reply(parsed.batch, std::move(refusals))) send(protocol::serialise(*reply));
    return std::nullopt;
  }
  ++in_flight_;
  switch (dispatch_of(parsed)) {
    case Dispatch::in_read:
      return parsed;
    case Dispatch::own_task: {
      auto self = shared_from_this();
      asio::co_spawn(
          link_->executor(),
          [self, parsed = std::move(parsed)]() mutable { return self->handle_parsed(std::move(parsed)); },
          asio::detached);
      return std::nullopt;
    }
    case Dispatch::in_order:
      break;
  }
  pending_.push_back(std::move(parsed));
  pending_signal_.cancel_one();
  return std::nullopt;
}

asio::awaitable<void> Session::request_worker() {
  auto self = shared_from_this();
  while (!closed_) {
    if (pending_.empty()) {
      co_await pending_signal_.async_wait(asio::as_tuple(asio::use_awaitable));
      continue;
    }
    protocol::ParsedLine parsed = std::move(pending_.front());
    pending_.pop_front();
    co_await handle_parsed(std::move(parsed));
  }
}

Session::Dispatch Session::dispatch_of(const protocol::ParsedLine& parsed) const {
  if (parsed.batch || parsed.items.size() != 1) return Dispatch::in_order;
  const auto* request = std::get_if<protocol::Request>(&parsed.items.front());
  if (request == nullptr) return Dispatch::in_read;  // an error answer needs no instrument
  const auto* entry = server_.methods().find(request->method);
  if (entry == nullptr) return Dispatch::in_read;  // method_not_found
  if (!entry->info.immediate) return Dispatch::in_order;
  return entry->info.never_waits ? Dispatch::in_read : Dispatch::own_task;
}

asio::awaitable<void> Session::handle_parsed(protocol::ParsedLine parsed) {
  auto self = shared_from_this();
  if (parsed.batch) {
    co_await run_batch(parsed);
  } else if (const auto* rejection = std::get_if<protocol::Rejection>(&parsed.items.front())) {
    send(protocol::serialise(rejection->response));
  } else if (auto response = co_await run_request(std::get<protocol::Request>(parsed.items.front()))) {
    send(std::move(*response));
  }
  --in_flight_;
  close_if_drained();
}

// A batch's reply is one line, so it must fit the output queue as a whole. Its
// members are serialised as they finish and counted: once the reply has
// outgrown the queue it can never be sent, so the remaining members do not run
// and the connection is closed, as send() would do. Without this bound 100
// journal.list pages in one 7 KiB line took tachyd to 240 MB before the reply
// was refused; the 850 that fit in a line would have taken about 2 GB.
// Between members the session yields, so a long batch does not keep the
// other connections waiting for more than one member's work.
asio::awaitable<void> Session::run_batch(const protocol::ParsedLine& parsed) {
  const std::size_t max_reply_bytes = server_.config().limits.max_queued_bytes;
  std::string reply = "[";
  bool empty = true;
  for (const auto& item : parsed.items) {
    co_await asio::post(link_->executor(), asio::use_awaitable);
    if (closed_) co_return;  // nobody can receive the answers
    std::optional<std::string> response;
    if (const auto* rejection = std::get_if<protocol::Rejection>(&item)) {
      response = protocol::serialise(rejection->response);
    } else {
      response = co_await run_request(std::get<protocol::Request>(item));
    }
    if (!response) continue;
    if (!empty) reply += ',';
    reply += *response;
    empty = false;
    if (reply.size() + 1 > max_reply_bytes) {
      log_warning("client {}: the reply to its batch of {} passed {} bytes: closing", peer_, parsed.items.size(),
                  max_reply_bytes);
      close(CloseReason::not_reading);
      co_return;
    }
  }
  if (empty) co_return;  // only notifications: no answer (JSON-RPC 2.0 §6)
  reply += ']';
  send(std::move(reply));
}

void Session::close_if_drained() {
  // queued_bytes_ also counts a batch being written: closing then would cut
  // the last answers short.
  if (input_closed_ && !closed_ && in_flight_ == 0 && queued_bytes_ == 0) close();
}

std::optional<RpcFailure> Session::admit(const protocol::MethodInfo& info) const {
  if (info.requires_auth && !authenticated_) {
    return RpcFailure::app(AppError::unauthorized, "call system.auth with the daemon's token first");
  }
  if (info.requires_control && !holds_control()) {
    return RpcFailure::app(AppError::not_controller,
                           server_.controller() == nullptr
                               ? std::string{"call control.acquire first"}
                               : fmt::format("another client ({}) holds control", server_.controller()->peer()));
  }
  return std::nullopt;
}

asio::awaitable<std::optional<std::string>> Session::run_request(const protocol::Request& request) {
  protocol::Outcome outcome;
  if (const auto* entry = server_.methods().find(request.method)) {
    if (auto refused = admit(entry->info)) {
      outcome = std::move(*refused);
    } else {
      try {
        outcome = co_await entry->handler(request.params, *this);
      } catch (const std::exception& error) {
        log_error("method {} threw: {}", request.method, error.what());
        outcome = protocol::handler_threw(request.method, error.what());
      }
    }
  } else {
    outcome = protocol::method_not_found(request.method);
  }
  if (request.is_notification()) co_return std::nullopt;
  co_return protocol::serialise_response(*request.id, outcome);
}

}  // namespace tachy::app
