// SPDX-License-Identifier: Apache-2.0
// A TCP connection on plain POSIX sockets for tests that must send what no
// client library would: partial lines, garbage, a byte at a time, a reset. It
// never interprets what it reads beyond splitting lines.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace tachy::testing {

class RawConnection {
 public:
  using Clock = std::chrono::steady_clock;

  /// Connects to 127.0.0.1:port; `receive_buffer_bytes` > 0 shrinks SO_RCVBUF
  /// first (a client that reads slowly then backs up into the daemon at once).
  /// Empty when the connection cannot be made.
  static std::unique_ptr<RawConnection> open(std::uint16_t port, int receive_buffer_bytes = 0) {
    const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
    if (fd < 0) return nullptr;
    if (receive_buffer_bytes > 0) {
      ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &receive_buffer_bytes, sizeof receive_buffer_bytes);
    }
    const int one = 1;
    ::setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(port);
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
      ::close(fd);
      return nullptr;
    }
    return std::unique_ptr<RawConnection>(new RawConnection(fd));
  }

  ~RawConnection() {
    if (fd_ >= 0) ::close(fd_);
  }
  RawConnection(const RawConnection&) = delete;
  RawConnection& operator=(const RawConnection&) = delete;

  /// Writes every byte (blocking); false once the daemon has closed.
  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }

  enum class Status { line, timeout, closed };
  struct Read {
    Status status;
    std::string line;  ///< without its "\n"
  };

  /// The next line within `timeout`, or why there is none.
  Read read_line(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      if (const auto end = buffer_.find('\n'); end != std::string::npos) {
        std::string line = buffer_.substr(0, end);
        buffer_.erase(0, end + 1);
        return {Status::line, std::move(line)};
      }
      switch (fill(deadline)) {
        case Fill::bytes:
          continue;
        case Fill::timeout:
          return {Status::timeout, {}};
        case Fill::closed:
          return {Status::closed, std::move(buffer_)};
      }
    }
  }

  /// Reads and discards until the daemon closes; false if it has not within `timeout`.
  bool wait_closed(std::chrono::milliseconds timeout) {
    const auto deadline = Clock::now() + timeout;
    for (;;) {
      buffer_.clear();
      const Fill filled = fill(deadline);
      if (filled == Fill::closed) return true;
      if (filled == Fill::timeout) return false;
    }
  }

  /// The sending side ends, as `nc -q` does at the end of its input.
  void shutdown_send() { ::shutdown(fd_, SHUT_WR); }

  /// Closes with a TCP reset (SO_LINGER 0): the client vanishes mid-whatever.
  void reset() {
    linger hard{1, 0};
    ::setsockopt(fd_, SOL_SOCKET, SO_LINGER, &hard, sizeof hard);
    ::close(fd_);
    fd_ = -1;
  }

 private:
  explicit RawConnection(int fd) : fd_(fd) {}

  enum class Fill { bytes, timeout, closed };

  /// Appends what arrives before `deadline` to the buffer.
  Fill fill(Clock::time_point deadline) {
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
      if (left <= 0) return Fill::timeout;
      pollfd p{fd_, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(left));
      if (ready < 0 && errno == EINTR) continue;
      if (ready == 0) return Fill::timeout;
      char chunk[65536];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) return Fill::closed;  // EOF, or a reset
      buffer_.append(chunk, static_cast<std::size_t>(n));
      return Fill::bytes;
    }
  }

  int fd_;
  std::string buffer_;
};

}  // namespace tachy::testing
