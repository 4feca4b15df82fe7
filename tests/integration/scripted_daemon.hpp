// SPDX-License-Identifier: Apache-2.0
// A tachyd assembled like app::Daemon, but over a scripted instrument whose
// next operation can be told to fail with any HAL error (with or without the
// instrument's own return code) and a journal that can be told to fail. It
// reaches, over TCP, the error codes the simulated instrument never produces
// (decode_error, instrument_fault, out_of_range, …). One extra method,
// test.throw, throws inside its handler (internal_error).
//
// Like DaemonFixture, the daemon runs on its own thread; the test touches its
// state only through on_daemon().
#pragma once

#include <algorithm>
#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/post.hpp>
#include <cmath>
#include <filesystem>
#include <functional>
#include <future>
#include <memory>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>

#include "schema_check.hpp"
#include "tachy/app/controller.hpp"
#include "tachy/app/event_bus.hpp"
#include "tachy/app/journal_file.hpp"
#include "tachy/app/methods.hpp"
#include "tachy/app/protocol_shapes.hpp"
#include "tachy/app/server.hpp"
#include "tachy/app/session.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/hal/instrument.hpp"
#include "tachy/protocol_client/client.hpp"

namespace tachy::testing {

/// Completes every operation at once (posted, never inline) with a fixed
/// reading, unless fail_next() armed an error for the next operation.
class ScriptedInstrument final : public hal::Instrument {
 public:
  explicit ScriptedInstrument(boost::asio::any_io_executor executor) : executor_(std::move(executor)) {}

  /// The next operation other than stop completes with this error.
  void fail_next(hal::Error error) { next_error_ = std::move(error); }
  /// The next measurement carries these quality flags (hal::quality::k*).
  void flag_next_measurement(std::uint32_t flags) { next_flags_ = flags; }
  /// The next operation other than stop does not complete until release()
  /// (or a stop, which completes it with cancelled as the HAL contract says).
  void hold_next() { hold_next_ = true; }
  void release() {
    if (held_) std::exchange(held_, nullptr)(std::nullopt);
  }
  bool holding() const { return static_cast<bool>(held_); }

  const hal::Clock& clock() const override { return clock_; }

  void async_info(hal::Timeout, hal::Handler<hal::InstrumentInfo> handler) override {
    hal::InstrumentInfo info;
    // Assigned from std::string temporaries: g++ 12 reports a false -Wrestrict
    // for a short literal assigned to a std::string here (GCC bug 105329).
    info.model = std::string("scripted");
    info.serial = std::string("TEST-1");
    info.firmware = std::string("0");
    info.capabilities = {true, true, false, true};
    // A 1", 2 mm + 2 ppm instrument with a 200 gon/s servo (figures of the kind a driver reports).
    info.angle_sigma_rad = 4.8e-6;
    for (auto* edm : {&info.edm_standard, &info.edm_fast, &info.edm_tracking, &info.edm_average}) {
      *edm = {2e-3, 2.0, 1, 1.5};
    }
    info.beam = {3e-3, 0.34e-3};
    info.servo = {{3.14, 3.14}, {3.14, 3.14}, std::chrono::duration<double>(0.3)};
    info.query_time_s = 0.05;
    info.figures_source = "scripted test instrument";
    complete(std::move(handler), std::move(info));
  }
  void async_angles(hal::Timeout, hal::Handler<hal::Angles> handler) override {
    complete(std::move(handler), hal::Angles{hz_rad_, v_rad_, clock_.now()});
  }
  void async_move_to(double hz_rad, double v_rad, hal::Timeout, hal::Handler<hal::MoveResult> handler) override {
    if (!next_error_) {
      hz_rad_ = hz_rad;
      v_rad_ = v_rad;
    }
    complete(std::move(handler), hal::MoveResult{hal::Angles{hz_rad_, v_rad_, clock_.now()}, {}});
  }
  void async_change_face(hal::Timeout, hal::Handler<hal::MoveResult> handler) override {
    if (!next_error_) {
      hz_rad_ = geometry::wrap_two_pi(hz_rad_ + geometry::kPi);
      v_rad_ = geometry::kTwoPi - v_rad_;
    }
    complete(std::move(handler), hal::MoveResult{hal::Angles{hz_rad_, v_rad_, clock_.now()}, {}});
  }
  void async_measure(hal::EdmMode mode, hal::Timeout, hal::Handler<hal::Measurement> handler) override {
    hal::Measurement m;
    m.hz_rad = hz_rad_;
    m.v_rad = v_rad_;
    m.distance_m = 5.0;
    m.mode = mode;
    m.time = clock_.now();
    m.flags = std::exchange(next_flags_, hal::quality::kNone);
    complete(std::move(handler), std::move(m));
  }
  void async_laser(bool, hal::Timeout, hal::Handler<hal::Done> handler) override {
    complete(std::move(handler), hal::Done{});
  }
  void async_capture(hal::Timeout, hal::Handler<hal::CameraImage> handler) override {
    post(std::move(handler), hal::Result<hal::CameraImage>(hal::Error{hal::ErrorCode::not_supported, "no camera", {}}));
  }
  void async_point_at_distance(double distance_m, hal::Timeout, hal::Handler<hal::BasePoint> handler) override {
    // Eqn. 4.4 at the current angles.
    const double s = distance_m * std::sin(v_rad_);
    complete(std::move(handler),
             hal::BasePoint{s * std::sin(hz_rad_), s * std::cos(hz_rad_), distance_m * std::cos(v_rad_)});
  }
  void async_point_at_pixel(double, double, double, hal::Timeout, hal::Handler<hal::BasePoint> handler) override {
    post(std::move(handler), hal::Result<hal::BasePoint>(hal::Error{hal::ErrorCode::not_supported, "no camera", {}}));
  }
  void async_stop(hal::Handler<hal::Done> handler) override {
    if (held_) std::exchange(held_, nullptr)(hal::Error{hal::ErrorCode::cancelled, "stopped", std::nullopt});
    post(std::move(handler), hal::Result<hal::Done>(hal::Done{}));
  }

 private:
  template <typename T>
  void complete(hal::Handler<T> handler, T value) {
    if (hold_next_) {
      hold_next_ = false;
      held_ = [this, handler = std::move(handler), value = std::move(value)](std::optional<hal::Error> error) mutable {
        if (error) {
          post(std::move(handler), hal::Result<T>(std::move(*error)));
        } else {
          post(std::move(handler), hal::Result<T>(std::move(value)));
        }
      };
      return;
    }
    if (next_error_) {
      hal::Error error = std::move(*next_error_);
      next_error_.reset();
      post(std::move(handler), hal::Result<T>(std::move(error)));
      return;
    }
    post(std::move(handler), hal::Result<T>(std::move(value)));
  }
  template <typename T>
  void post(hal::Handler<T> handler, hal::Result<T> result) {
    boost::asio::post(executor_, [handler = std::move(handler), result = std::move(result)]() mutable {
      handler(std::move(result));
    });
  }

  boost::asio::any_io_executor executor_;
  hal::SteadyClock clock_;
  std::optional<hal::Error> next_error_;
  std::uint32_t next_flags_ = hal::quality::kNone;
  bool hold_next_ = false;
  std::function<void(std::optional<hal::Error>)> held_;
  double hz_rad_ = 0.5;
  double v_rad_ = 1.5;
};

class ScriptedDaemon {
 public:
  /// Runs f on the daemon's thread and waits for its result.
  template <typename F>
  auto on_daemon(F f) {
    std::packaged_task<decltype(f())()> task(std::move(f));
    auto future = task.get_future();
    boost::asio::post(io_, [&task] { task(); });
    return future.get();
  }

  ScriptedDaemon() {
    std::random_device rd;
    journal_dir_ = std::filesystem::temp_directory_path() /
                   ("tachy-scripted-" + std::to_string(rd()) + "-" + std::to_string(rd()));
    auto journal = app::JournalFile::open(journal_dir_, "station");
    if (auto* error = std::get_if<app::JournalError>(&journal)) throw std::runtime_error(error->message);
    journal_ = std::make_unique<app::JournalFile>(std::get<app::JournalFile>(std::move(journal)));
    instrument_ = std::make_unique<ScriptedInstrument>(io_.get_executor());
    app::JournalAppend append = [this](core::JournalRecord record) -> std::variant<std::uint64_t, std::string> {
      if (fail_journal_) return std::string{"scripted journal failure (disk full)"};
      auto appended = journal_->append(std::move(record));
      if (auto* error = std::get_if<app::JournalError>(&appended)) return error->message;
      return std::get<core::JournalRecord>(appended).id;
    };
    app::ControllerConfig controller_config;
    controller_ = std::make_unique<app::Controller>(io_.get_executor(), *instrument_, events_, std::move(append),
                                                    controller_config);
    auto models = app::InstrumentModelStore::open(journal_dir_);
    if (auto* error = std::get_if<std::string>(&models)) throw std::runtime_error(*error);
    models_ = std::make_unique<app::InstrumentModelStore>(std::get<app::InstrumentModelStore>(std::move(models)));
    app::ServerConfig server_config;
    server_config.listen = {"127.0.0.1", 0};
    server_ = std::make_unique<app::Server>(io_.get_executor(), events_, server_config);
    services_ = std::make_unique<app::Services>(
        app::Services{*controller_, *server_, *journal_, [this] { update_angles_rate(); }, *models_});
    server_->on_subscriptions_changed = [this] { update_angles_rate(); };
    auto& methods = server_->methods();
    app::register_system_methods(methods, *services_);
    app::register_instrument_methods(methods, *services_);
    app::register_control_and_event_methods(methods, *services_);
    app::register_job_methods(methods, *services_);
    app::register_journal_methods(methods, *services_);
    methods.add({"test.throw", "a handler that throws (internal_error)", false, true},
                [](const nlohmann::json&, app::Session&) -> boost::asio::awaitable<protocol::Outcome> {
                  throw std::runtime_error("scripted handler bug");
                  co_return nlohmann::json::object();
                });
    schema_ = std::make_shared<const nlohmann::json>(app::protocol_schema_document(methods));
    server_->bind();
    port_ = server_->port();
    boost::asio::co_spawn(io_, server_->run(), boost::asio::detached);
    thread_ = std::thread([this] { io_.run(); });
  }

  ~ScriptedDaemon() {
    on_daemon([this] {
      server_->stop();
      controller_->set_angles_rate(0.0);
      io_.stop();
      return 0;
    });
    thread_.join();
    server_.reset();
    controller_.reset();
    std::error_code ignored;
    std::filesystem::remove_all(journal_dir_, ignored);
  }

  ScriptedDaemon(const ScriptedDaemon&) = delete;
  ScriptedDaemon& operator=(const ScriptedDaemon&) = delete;

  std::unique_ptr<protocol_client::Client> connect() const {
    auto client = protocol_client::Client::connect("127.0.0.1", port_, std::chrono::seconds(5));
    if (auto* error = std::get_if<protocol_client::TransportError>(&client)) throw std::runtime_error(error->message);
    auto connected = std::move(std::get<std::unique_ptr<protocol_client::Client>>(client));
    connected->check_messages(schema_check(schema_));  // every answer is checked against the schema
    return connected;
  }

  /// The instrument's next operation fails with `error`.
  void fail_next(hal::Error error) {
    on_daemon([this, &error] {
      instrument_->fail_next(std::move(error));
      return 0;
    });
  }
  void flag_next_measurement(std::uint32_t flags) {
    on_daemon([this, flags] {
      instrument_->flag_next_measurement(flags);
      return 0;
    });
  }
  void hold_next() {
    on_daemon([this] {
      instrument_->hold_next();
      return 0;
    });
  }
  void release() {
    on_daemon([this] {
      instrument_->release();
      return 0;
    });
  }
  /// Waits until the instrument holds an operation (it was started).
  bool wait_until_holding() {
    for (int i = 0; i < 500; ++i) {
      if (on_daemon([this] { return instrument_->holding(); })) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return false;
  }
  void fail_journal(bool on) {
    on_daemon([this, on] {
      fail_journal_ = on;
      return 0;
    });
  }

 private:
  void update_angles_rate() {
    double rate = 0.0;
    for (const auto& session : server_->sessions()) {
      if (session->subscribed(app::Topic::angles)) rate = std::max(rate, session->angles_rate_hz());
    }
    controller_->set_angles_rate(rate);
  }

  boost::asio::io_context io_;
  std::filesystem::path journal_dir_;
  std::unique_ptr<app::JournalFile> journal_;
  std::unique_ptr<app::InstrumentModelStore> models_;
  std::unique_ptr<ScriptedInstrument> instrument_;
  app::EventBus events_;
  std::unique_ptr<app::Controller> controller_;
  std::unique_ptr<app::Server> server_;
  std::unique_ptr<app::Services> services_;
  bool fail_journal_ = false;
  std::shared_ptr<const nlohmann::json> schema_;
  std::uint16_t port_ = 0;
  std::thread thread_;
};

}  // namespace tachy::testing
