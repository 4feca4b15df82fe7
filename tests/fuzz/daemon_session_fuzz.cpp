// SPDX-License-Identifier: Apache-2.0
// The whole request path of tachyd on arbitrary bytes: a real daemon on the
// simulated instrument (instant virtual time), one TCP connection per input
// that sends the bytes and half-closes, as `nc -q` does. The daemon must
// answer and close the connection within a deadline (a hang is a finding),
// and must still answer a ping afterwards.
#include <boost/asio/buffers_iterator.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/streambuf.hpp>
#include <boost/asio/write.hpp>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "tachy/app/daemon.hpp"
#include "tachy/app/daemon_options.hpp"

namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

struct Harness {
  asio::io_context io;
  std::unique_ptr<tachy::app::Daemon> daemon;

  Harness() {
    tachy::app::DaemonOptions options;
    options.listen = {"127.0.0.1", 0};
    options.journal_dir = (std::filesystem::temp_directory_path() / ("tachy-fuzz-" + std::to_string(getpid()))).string();
    auto created = tachy::app::Daemon::create(io, options);
    if (auto* error = std::get_if<std::string>(&created)) {
      std::fprintf(stderr, "daemon: %s\n", error->c_str());
      std::abort();
    }
    daemon = std::move(std::get<std::unique_ptr<tachy::app::Daemon>>(created));
    daemon->start();
  }

  /// Sends `bytes`, half-closes, and returns what the daemon answered before
  /// it closed. Aborts when it does not close within the deadline.
  std::string exchange(const std::string& bytes) {
    tcp::socket socket(io);
    socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), daemon->port()));
    std::string answer;
    bool closed = false;
    asio::async_write(socket, asio::buffer(bytes), [&](boost::system::error_code ec, std::size_t) {
      if (!ec) socket.shutdown(tcp::socket::shutdown_send, ec);
    });
    auto buffer = std::make_shared<asio::streambuf>();
    std::function<void()> read_more = [&] {
      socket.async_read_some(buffer->prepare(65536), [&](boost::system::error_code ec, std::size_t n) {
        buffer->commit(n);
        if (ec) {
          closed = true;
          return;
        }
        if (buffer->size() > (64u << 20)) std::abort();  // answers must stay bounded
        read_more();
      });
    };
    read_more();
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!closed && std::chrono::steady_clock::now() < deadline) io.run_for(std::chrono::milliseconds(10));
    if (!closed) {
      std::fprintf(stderr, "the daemon did not close the connection within 10 s\n");
      std::abort();
    }
    answer.assign(asio::buffers_begin(buffer->data()), asio::buffers_end(buffer->data()));
    return answer;
  }
};

Harness& harness() {
  static Harness h;
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto& h = harness();
  h.exchange(std::string(reinterpret_cast<const char*>(data), size));
  // Still alive and answering.
  const std::string pong = h.exchange("{\"jsonrpc\":\"2.0\",\"id\":1,\"method\":\"system.ping\"}\n");
  if (pong.find("\"result\"") == std::string::npos) {
    std::fprintf(stderr, "no answer to a ping after the input: %s\n", pong.c_str());
    std::abort();
  }
  return 0;
}
