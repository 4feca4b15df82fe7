// SPDX-License-Identifier: Apache-2.0
// Protocol round trips over loopback: system.ping (answered at once) and
// instrument.angles (a reading from the simulated instrument through the
// controller) with 1 and with 64 concurrent clients, against an in-process
// tachyd on the simulated instrument. Baseline: the same clients against a
// bare NDJSON responder (read a line, write a line) — what TCP on loopback
// and the client itself cost. The clients run on one thread of their own
// (bench_load_clients.hpp).
//
// Two loads with 64 clients:
//  - saturating: each client sends its next request as soon as the answer
//    is in, so 64 requests are always queued and a round trip is about 64
//    times the cost of one request at the slower end (the throughput figure
//    says which): a throughput test, bounded below by the client itself;
//  - paced: each client sends at 50 Hz (the angle stream's rate), the 64
//    phases spread evenly over the period, never more than one request in
//    flight — 64 terminals polling the instrument, 3 200 requests/s.
// An error answer (`busy`) is counted (notes) and left out of the latencies.
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read_until.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include "bench_load_clients.hpp"
#include "bench_report.hpp"
#include "tachy/app/daemon.hpp"

namespace tachy::lab {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

/// A server on its own thread and io_context; stopped and joined on destruction.
class ServerThread {
 public:
  template <typename Start>
  explicit ServerThread(Start start) {
    std::promise<std::uint16_t> port;
    auto ready = port.get_future();
    thread_ = std::thread([this, start, &port] {
      try {
        port.set_value(start(io_));
      } catch (...) {
        port.set_exception(std::current_exception());
        return;
      }
      io_.run();
    });
    try {
      port_ = ready.get();
    } catch (...) {
      thread_.join();
      throw;
    }
  }
  ~ServerThread() { join(); }
  /// Stops the io_context and waits for the thread; the io_context itself
  /// lives on until destruction, so objects using it can go first.
  void join() {
    if (!thread_.joinable()) return;
    io_.stop();
    thread_.join();
  }
  std::uint16_t port() const { return port_; }
  asio::io_context& io() { return io_; }

 private:
  asio::io_context io_;
  std::thread thread_;
  std::uint16_t port_ = 0;
};

asio::awaitable<void> respond_lines(tcp::socket socket) {
  std::string buffer;
  const std::string reply = R"({"id":1,"jsonrpc":"2.0","result":{"pong":true}})" "\n";
  for (;;) {
    const std::size_t n = co_await asio::async_read_until(socket, asio::dynamic_buffer(buffer), '\n', asio::use_awaitable);
    buffer.erase(0, n);
    co_await asio::async_write(socket, asio::buffer(reply), asio::use_awaitable);
  }
}

asio::awaitable<void> accept_lines(std::shared_ptr<tcp::acceptor> acceptor) {
  for (;;) {
    tcp::socket socket = co_await acceptor->async_accept(asio::use_awaitable);
    socket.set_option(tcp::no_delay(true));
    asio::co_spawn(acceptor->get_executor(), respond_lines(std::move(socket)), asio::detached);
  }
}

}  // namespace

void bench_protocol(BenchReport& report, const BenchSettings& settings) {
  const std::filesystem::path journal =
      std::filesystem::temp_directory_path() / fmt::format("tachy-bench-{}", ::getpid());
  std::unique_ptr<app::Daemon> daemon;
  {
    ServerThread tachyd([&](asio::io_context& io) -> std::uint16_t {
      app::DaemonOptions options;
      options.listen = {"127.0.0.1", 0};
      options.journal_dir = journal.string();
      auto created = app::Daemon::create(io, options);
      if (auto* error = std::get_if<std::string>(&created)) throw std::runtime_error("tachyd: " + *error);
      daemon = std::move(std::get<std::unique_ptr<app::Daemon>>(created));
      daemon->start();
      return daemon->port();
    });
    // Stops the daemon on its own thread and destroys it while its
    // io_context still exists, on every way out of this scope.
    struct StopDaemon {
      ServerThread& thread;
      std::unique_ptr<app::Daemon>& daemon;
      ~StopDaemon() {
        std::promise<void> stopped;
        asio::post(thread.io(), [&] {
          daemon->stop();
          stopped.set_value();
        });
        stopped.get_future().wait();
        thread.join();
        daemon.reset();
      }
    } stop_daemon{tachyd, daemon};
    ServerThread responder([](asio::io_context& io) -> std::uint16_t {
      auto acceptor = std::make_shared<tcp::acceptor>(io, tcp::endpoint{asio::ip::make_address("127.0.0.1"), 0});
      asio::co_spawn(io, accept_lines(acceptor), asio::detached);
      return acceptor->local_endpoint().port();
    });

    const std::size_t single = settings.quick ? 200 : 3000;
    const std::size_t each_of_64 = settings.quick ? 10 : 1000;
    const std::size_t paced_each_of_64 = settings.quick ? 10 : 100;  // 2 s at 50 Hz
    constexpr auto kPacedPeriod = std::chrono::milliseconds(20);
    for (const char* method : {"system.ping", "instrument.angles"}) {
      const std::string key = std::string(method) == "system.ping" ? "ping" : "angles";
      for (const std::size_t clients : {std::size_t{1}, std::size_t{64}}) {
        const std::size_t requests = clients == 1 ? single : each_of_64;
        const LoadResult base = run_load({responder.port(), method, clients, requests});
        const LoadResult got = run_load({tachyd.port(), method, clients, requests});
        const std::string suffix = fmt::format("{}_client{}", clients, clients == 1 ? "" : "s");
        const std::string what = fmt::format("bare NDJSON responder, {} client(s)", clients);
        const std::optional<double> target = clients == 64 ? std::optional<double>(1000.0) : std::nullopt;
        report.add({fmt::format("protocol.{}.p50.{}", key, suffix), got.percentile(0.50) * 1e6, "us",
                    base.percentile(0.50) * 1e6, what, std::nullopt, false});
        report.add({fmt::format("protocol.{}.p99.{}", key, suffix), got.percentile(0.99) * 1e6, "us",
                    base.percentile(0.99) * 1e6, what, target, false});
        report.add({fmt::format("protocol.{}.throughput.{}", key, suffix), got.throughput(), "req/s",
                    base.throughput(), what, std::nullopt, true});
        report.note(fmt::format("protocol.{}.{}.ok_answers", key, suffix), got.latencies_s.size());
        report.note(fmt::format("protocol.{}.{}.error_answers", key, suffix), got.errors);
      }
      const LoadResult base = run_load({responder.port(), method, 64, paced_each_of_64, kPacedPeriod});
      const LoadResult got = run_load({tachyd.port(), method, 64, paced_each_of_64, kPacedPeriod});
      const std::string what = "bare NDJSON responder, 64 clients at 50 Hz";
      report.add({fmt::format("protocol.{}.p50.64_clients_50hz", key), got.percentile(0.50) * 1e6, "us",
                  base.percentile(0.50) * 1e6, what, std::nullopt, false});
      report.add({fmt::format("protocol.{}.p99.64_clients_50hz", key), got.percentile(0.99) * 1e6, "us",
                  base.percentile(0.99) * 1e6, what, 1000.0, false});
      report.note(fmt::format("protocol.{}.64_clients_50hz.ok_answers", key), got.latencies_s.size());
      report.note(fmt::format("protocol.{}.64_clients_50hz.error_answers", key), got.errors);
    }
  }
  std::error_code ignored;
  std::filesystem::remove_all(journal, ignored);
}

}  // namespace tachy::lab
