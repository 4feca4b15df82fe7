// SPDX-License-Identifier: Apache-2.0
#include "bench_load_clients.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <fmt/format.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string_view>
#include <utility>

namespace tachy::lab {
namespace {

using Clock = std::chrono::steady_clock;

/// A file descriptor closed on destruction.
class Fd {
 public:
  explicit Fd(int fd = -1) : fd_(fd) {}
  Fd(Fd&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  Fd& operator=(Fd&& other) noexcept {
    std::swap(fd_, other.fd_);
    return *this;
  }
  Fd(const Fd&) = delete;
  Fd& operator=(const Fd&) = delete;
  ~Fd() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }

 private:
  int fd_;
};

[[noreturn]] void fail(std::string_view what) {
  throw std::runtime_error(fmt::format("bench: {}: {}", what, std::strerror(errno)));
}

Fd connect_to(std::uint16_t port) {
  Fd socket(::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0));
  if (socket.get() < 0) fail("socket");
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(port);
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(socket.get(), reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    fail(fmt::format("connect to 127.0.0.1:{}", port));
  }
  const int on = 1;
  ::setsockopt(socket.get(), IPPROTO_TCP, TCP_NODELAY, &on, sizeof on);
  // Non-blocking only after the connect, which on loopback is immediate.
  if (::fcntl(socket.get(), F_SETFL, ::fcntl(socket.get(), F_GETFL) | O_NONBLOCK) != 0) fail("fcntl");
  return socket;
}

struct Connection {
  explicit Connection(Fd connected) : socket(std::move(connected)) {}
  Fd socket;
  std::string received;  ///< bytes after the last complete answer
  std::size_t sent = 0;  ///< requests sent, warm-up included
  bool in_flight = false;
  Clock::time_point sent_at{};
  Clock::time_point next_send{};  ///< paced runs: when the next request is due
};

class LoadRun {
 public:
  explicit LoadRun(const LoadPlan& plan) : plan_(plan), total_(plan.requests + kWarmupRequests) {
    epoll_ = Fd(::epoll_create1(EPOLL_CLOEXEC));
    if (epoll_.get() < 0) fail("epoll_create1");
    timer_ = Fd(::timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC));
    if (timer_.get() < 0) fail("timerfd_create");
    watch(timer_.get(), kTimerTag);
    connections_.reserve(plan.clients);
    for (std::size_t i = 0; i < plan.clients; ++i) {
      connections_.emplace_back(connect_to(plan.port));
      watch(connections_.back().socket.get(), i);
    }
  }

  LoadResult run() {
    const auto started = Clock::now();
    const auto deadline = started + plan_.timeout;
    for (std::size_t i = 0; i < connections_.size(); ++i) {
      Connection& connection = connections_[i];
      connection.next_send = started + paced_phase(i);
      if (!paced()) send_next(connection);
    }
    std::vector<epoll_event> events(connections_.size() + 1);
    while (finished_ < connections_.size()) {
      if (Clock::now() > deadline) {
        throw std::runtime_error(fmt::format("bench: {} clients of {} did not finish within {} s",
                                             connections_.size() - finished_, connections_.size(),
                                             plan_.timeout.count()));
      }
      if (paced()) send_due();
      const int ready = ::epoll_wait(epoll_.get(), events.data(), static_cast<int>(events.size()), 1000);
      if (ready < 0) {
        if (errno == EINTR) continue;
        fail("epoll_wait");
      }
      for (int k = 0; k < ready; ++k) {
        const std::uint64_t tag = events[static_cast<std::size_t>(k)].data.u64;
        if (tag == kTimerTag) {
          std::uint64_t expirations = 0;
          [[maybe_unused]] const auto n = ::read(timer_.get(), &expirations, sizeof expirations);
          continue;
        }
        receive(connections_[tag]);
      }
    }
    result_.wall_s = std::chrono::duration<double>(Clock::now() - started).count();
    if (result_.latencies_s.empty()) throw std::runtime_error("bench: no " + plan_.method + " call succeeded");
    std::sort(result_.latencies_s.begin(), result_.latencies_s.end());
    return std::move(result_);
  }

 private:
  static constexpr std::uint64_t kTimerTag = std::numeric_limits<std::uint64_t>::max();

  bool paced() const { return plan_.period > Clock::duration::zero(); }
  Clock::duration paced_phase(std::size_t i) const {
    return plan_.period * static_cast<Clock::rep>(i) / static_cast<Clock::rep>(connections_.size());
  }

  void watch(int fd, std::uint64_t tag) {
    epoll_event event{};
    event.events = EPOLLIN;
    event.data.u64 = tag;
    if (::epoll_ctl(epoll_.get(), EPOLL_CTL_ADD, fd, &event) != 0) fail("epoll_ctl");
  }

  void send_next(Connection& connection) {
    const auto id = connection.sent + 1;
    const auto end = fmt::format_to_n(line_, sizeof line_, R"({{"jsonrpc":"2.0","id":{},"method":"{}"}})" "\n", id,
                                      plan_.method);
    if (end.size > sizeof line_) throw std::runtime_error("bench: method name too long");
    connection.sent_at = Clock::now();
    // One short line on a connection with nothing else in flight: the
    // kernel takes it whole or the connection is broken.
    const auto size = static_cast<std::size_t>(end.size);
    if (::send(connection.socket.get(), line_, size, MSG_NOSIGNAL) != static_cast<ssize_t>(size)) fail("send");
    ++connection.sent;
    connection.in_flight = true;
  }

  // Sends what is due and sets the timer to the next due request.
  void send_due() {
    auto now = Clock::now();
    Clock::time_point next = Clock::time_point::max();
    for (Connection& connection : connections_) {
      if (connection.in_flight || connection.sent >= total_) continue;
      if (connection.next_send <= now) {
        connection.next_send += plan_.period;
        send_next(connection);
        now = Clock::now();
      } else {
        next = std::min(next, connection.next_send);
      }
    }
    if (next == Clock::time_point::max()) return;
    const auto since_epoch = std::chrono::duration_cast<std::chrono::nanoseconds>(next.time_since_epoch()).count();
    itimerspec when{};
    when.it_value.tv_sec = static_cast<time_t>(since_epoch / 1'000'000'000);
    when.it_value.tv_nsec = static_cast<long>(since_epoch % 1'000'000'000);
    if (::timerfd_settime(timer_.get(), TFD_TIMER_ABSTIME, &when, nullptr) != 0) fail("timerfd_settime");
  }

  void receive(Connection& connection) {
    char buffer[4096];
    const ssize_t n = ::recv(connection.socket.get(), buffer, sizeof buffer, 0);
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK || errno == EINTR)) return;
    if (n < 0) fail("recv");
    if (n == 0) throw std::runtime_error("bench: the server closed a connection");
    const auto now = Clock::now();
    connection.received.append(buffer, static_cast<std::size_t>(n));
    const std::size_t newline = connection.received.find('\n');
    if (newline == std::string::npos) return;
    if (!connection.in_flight || newline + 1 != connection.received.size()) {
      throw std::runtime_error("bench: an answer nobody asked for");
    }
    // An error answer (busy: another client's reading occupies the
    // instrument) is counted, not timed: the figures are round trips that
    // delivered what was asked for.
    const bool error = connection.received.find("\"error\":") < newline;
    connection.received.clear();
    connection.in_flight = false;
    if (connection.sent > kWarmupRequests) {
      if (error) {
        ++result_.errors;
      } else {
        result_.latencies_s.push_back(std::chrono::duration<double>(now - connection.sent_at).count());
      }
    }
    if (connection.sent >= total_) {
      ++finished_;
      return;
    }
    if (!paced()) {
      send_next(connection);
    } else {
      connection.next_send = std::max(connection.next_send, now);
    }
  }

  const LoadPlan& plan_;
  const std::size_t total_;
  Fd epoll_;
  Fd timer_;
  std::vector<Connection> connections_;
  std::size_t finished_ = 0;
  char line_[256] = {};
  LoadResult result_;
};

}  // namespace

double LoadResult::percentile(double p) const {
  const auto i = static_cast<std::size_t>(p * static_cast<double>(latencies_s.size() - 1) + 0.5);
  return latencies_s[std::min(i, latencies_s.size() - 1)];
}

double LoadResult::throughput() const { return static_cast<double>(latencies_s.size()) / wall_s; }

LoadResult run_load(const LoadPlan& plan) {
  if (plan.clients == 0 || plan.requests == 0) throw std::invalid_argument("bench: a load needs clients and requests");
  LoadRun run(plan);
  return run.run();
}

}  // namespace tachy::lab
