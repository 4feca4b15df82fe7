// SPDX-License-Identifier: Apache-2.0
// tachyd assembled: the instrument chosen by the options, the journal, the
// controller, the protocol server and its methods, on one io_context. Used by
// main() and, in-process, by the integration tests.
#pragma once

#include <boost/asio/io_context.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <variant>

#include "tachy/app/controller.hpp"
#include "tachy/app/daemon_options.hpp"
#include "tachy/app/event_bus.hpp"
#include "tachy/app/http_server.hpp"
#include "tachy/app/instrument_model_store.hpp"
#include "tachy/app/journal_file.hpp"
#include "tachy/app/methods.hpp"
#include "tachy/app/server.hpp"
#include "tachy/hal/instrument.hpp"

namespace tachy::app {

/// The concurrency hint for the io_context a Daemon runs on. One thread runs
/// it and touches its sockets; other threads only post to it (the CAD
/// worker's results), so the scheduler keeps its lock and each socket
/// operation is spared its own (≈ 0.25k instructions of an instrument.angles
/// call, callgrind).
inline constexpr int kDaemonConcurrencyHint = BOOST_ASIO_CONCURRENCY_HINT_UNSAFE_IO;

class Daemon {
 public:
  /// Builds everything; an error message when the options cannot be served
  /// (unknown scene or profile, unusable journal directory, a non-loopback
  /// address without a token, …). Nothing is listening yet.
  static std::variant<std::unique_ptr<Daemon>, std::string> create(boost::asio::io_context& io,
                                                                    const DaemonOptions& options);
  ~Daemon();

  /// Binds the listening socket and starts accepting; throws on bind errors.
  void start();
  /// Binds and starts the HTTP port when --http is given; throws on bind errors.
  void start_http();
  /// Stops accepting, closes every connection and cancels the angles stream.
  void stop();

  std::uint16_t port() const { return server_->port(); }
  /// The HTTP port, when --http is given (after start_http()).
  std::optional<std::uint16_t> http_port() const {
    return http_ ? std::optional<std::uint16_t>(http_->port()) : std::nullopt;
  }
  Controller& controller() { return *controller_; }
  Server& server() { return *server_; }
  JournalFile& journal() { return *journal_; }
  /// The instrument the daemon drives (a test may cast it to its implementation).
  hal::Instrument& instrument() { return *instrument_; }

 private:
  Daemon() = default;
  /// --hal geocom: the GeoCOM driver on --device; an error message or nothing.
  static std::optional<std::string> create_geocom(boost::asio::io_context& io, const DaemonOptions& options,
                                                  Daemon& daemon, ControllerConfig& config);
  /// --hal sim: the simulated instrument on --scene and --profile; an error message or nothing.
  static std::optional<std::string> create_simulator(boost::asio::io_context& io, const DaemonOptions& options,
                                                     Daemon& daemon, ControllerConfig& config);
  void update_angles_rate();

  boost::asio::any_io_executor executor_;
  std::unique_ptr<hal::Instrument> instrument_;
  /// Methods only this instrument has (sim.* on the simulator), or empty.
  std::function<void(MethodTable&)> register_instrument_methods_;
  std::unique_ptr<JournalFile> journal_;
  std::unique_ptr<InstrumentModelStore> models_;
  std::unique_ptr<EventBus> events_;
  std::unique_ptr<Controller> controller_;
  std::unique_ptr<Server> server_;
  std::unique_ptr<HttpServer> http_;  ///< --http, or none
  std::unique_ptr<Services> services_;
};

}  // namespace tachy::app
