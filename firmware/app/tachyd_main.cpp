// SPDX-License-Identifier: Apache-2.0
// tachyd: the controller daemon. One thread, one io_context.
#include <boost/asio/error.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/system/system_error.hpp>
#include <csignal>
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include <fmt/core.h>

#include "tachy/app/daemon.hpp"
#include "tachy/app/daemon_options.hpp"
#include "tachy/app/log.hpp"
#include "tachy/app/version.hpp"

int main(int argc, char** argv) {
  using namespace tachy::app;
  const std::vector<std::string> args(argv + 1, argv + argc);
  const auto parsed = parse_daemon_options(args);
  if (const auto* exit = std::get_if<ParseExit>(&parsed)) {
    fmt::print(exit->exit_code == 0 ? stdout : stderr, "{}", exit->text);
    return exit->exit_code;
  }
  const auto& options = std::get<DaemonOptions>(parsed);

  boost::asio::io_context io(kDaemonConcurrencyHint);
  auto created = Daemon::create(io, options);
  if (auto* error = std::get_if<std::string>(&created)) {
    log_error("{}", *error);
    return 1;
  }
  auto& daemon = *std::get<std::unique_ptr<Daemon>>(created);
  // Binds one port; false (and the reason logged) when it cannot.
  const auto listen = [](const char* option, const ListenAddress& address, auto&& bind) {
    try {
      bind();
      return true;
    } catch (const boost::system::system_error& error) {
      // The error's own text names Asio's source file; the user needs the reason and what to do.
      const bool in_use = error.code() == boost::asio::error::address_in_use;
      log_error("cannot listen on {}:{}: {}{}", address.host, address.port, error.code().message(),
                in_use ? fmt::format(" (another tachyd may be running there; stop it or choose another {} HOST:PORT)",
                                     option)
                       : std::string{});
    } catch (const std::exception& error) {
      log_error("cannot listen on {}:{}: {}", address.host, address.port, error.what());
    }
    return false;
  };
  if (!listen("--listen", options.listen, [&] { daemon.start(); })) return 1;
  if (options.http && !listen("--http", *options.http, [&] { daemon.start_http(); })) return 1;

  boost::asio::signal_set signals(io, SIGINT, SIGTERM);
  signals.async_wait([&](const boost::system::error_code& ec, int signal_number) {
    if (ec) return;
    log_info("signal {} received, shutting down", signal_number);
    daemon.stop();
    io.stop();
  });

  log_info("tachyd {} listening on {}:{} (hal={} scene={} profile={} seed={} journal={})", kVersion,
           options.listen.host, daemon.port(), options.hal == HalKind::sim ? "sim" : "geocom", options.scene,
           options.profile, options.seed, daemon.journal().path().string());
  if (const auto http_port = daemon.http_port()) {
    log_info("status page and JSON-RPC WebSocket (/rpc) at http://{}:{}/", options.http->host, *http_port);
  }
  io.run();
  log_info("stopped");
  return 0;
}
