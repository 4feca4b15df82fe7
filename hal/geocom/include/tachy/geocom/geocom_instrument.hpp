// SPDX-License-Identifier: Apache-2.0
// hal::Instrument over Leica GeoCOM: the real instrument (serial, TCP) or the
// emulator (in-memory link, pty, TCP). It keeps every rule of
// hal/instrument.hpp: handlers exactly once and never inline, a deadline on
// every operation (no RPC of an operation outlives it), busy for a second
// operation, async_stop at any time (the operation in flight completes with
// cancelled first).
//
// Each operation is a short sequence of RPCs (docs/geocom.md "Driver"
// tabulates them) run as a coroutine over the RpcChannel. What the channel
// gives back is judged here: 0 and the warnings 1283/1284/1288/1289 are
// success (warnings set quality flags), 1285 is angles-only (measure then
// fails with no_target, the angles in its message), 3081/27 are
// not_supported, and a reply with fewer values than its RPC returns is a
// decode_error whatever its rc.
//
// The instrument identity (name, serial, versions, device configuration) is
// read once per connection, before the first operation that needs it; it
// selects the generation and with it the RPC variants (generation.hpp).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/awaitable.hpp>
#include <boost/asio/steady_timer.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "tachy/geocom/byte_link.hpp"
#include "tachy/geocom/generation.hpp"
#include "tachy/geocom/positioning_timeout.hpp"
#include "tachy/geocom/rpc_channel.hpp"
#include "tachy/geocom/trace_writer.hpp"
#include "tachy/hal/instrument.hpp"

namespace tachy::geocom {

struct GeoComOptions {
  ChannelOptions channel;
  /// AUT_SetTol (9007) after each connect when set: positioning tolerance
  /// of both axes [rad]; unset keeps the instrument's own setting.
  std::optional<double> position_tolerance_rad;
  int pos_mode = pos_mode::kNormal;      ///< AUT_MakePositioning
  int inc_mode = inc_mode::kAutomatic;   ///< TMC calls: 1 = inclination from the model
  /// Sends the bare abort character 'c' when stop() finds a positioning in
  /// flight (clients do this; not in the manual, so it can be turned off).
  bool abort_character = true;
  /// After AUT_MakePositioning, read the encoders (TMC_GetAngle5) for
  /// MoveResult::reached. Off by default: a successful positioning puts the
  /// axes within the AUT tolerance of the commanded angles, which are then
  /// reported, and the extra RPC per point is saved (it would also shift the
  /// emulator's noise sequence against SimInstrument's, see geocom_device.hpp).
  bool read_angles_after_move = false;
};

class GeoComInstrument final : public hal::Instrument {
 public:
  /// Throws std::invalid_argument for a null link or unusable options.
  GeoComInstrument(boost::asio::any_io_executor executor, std::unique_ptr<ByteLink> link, GeoComOptions options = {},
                   TraceSink* trace = nullptr);
  /// The same, owning its trace (the daemon's --geocom-trace file).
  GeoComInstrument(boost::asio::any_io_executor executor, std::unique_ptr<ByteLink> link, GeoComOptions options,
                   std::unique_ptr<TraceSink> trace);
  ~GeoComInstrument() override;
  GeoComInstrument(const GeoComInstrument&) = delete;
  GeoComInstrument& operator=(const GeoComInstrument&) = delete;

  /// Connects (leading LF, COM_NullProc probe) and keeps reconnecting.
  void start();
  void shutdown();

  // hal::Instrument
  const hal::Clock& clock() const override { return clock_; }
  void async_info(hal::Timeout timeout, hal::Handler<hal::InstrumentInfo> handler) override;
  void async_angles(hal::Timeout timeout, hal::Handler<hal::Angles> handler) override;
  void async_move_to(double hz_rad, double v_rad, hal::Timeout timeout, hal::Handler<hal::MoveResult> handler) override;
  /// AUT_ChangeFace 9028 (pos_mode, ATR off), then TMC_GetAngle5 for
  /// `reached`; the positioning timeout class of move_to.
  void async_change_face(hal::Timeout timeout, hal::Handler<hal::MoveResult> handler) override;
  void async_measure(hal::EdmMode mode, hal::Timeout timeout, hal::Handler<hal::Measurement> handler) override;
  void async_laser(bool on, hal::Timeout timeout, hal::Handler<hal::Done> handler) override;
  void async_capture(hal::Timeout timeout, hal::Handler<hal::CameraImage> handler) override;
  /// IP_DIST: eqn. 4.4 at the angles the instrument reports now (TMC_GetAngle5;
  /// the instrument applied its own corrections to them), docs/geocom.md
  /// "Point transfer".
  void async_point_at_distance(double distance_m, hal::Timeout timeout, hal::Handler<hal::BasePoint> handler) override;
  /// IP_IMG: the pixel's ray through the camera intrinsics on the spherical
  /// model at the reported angles; not_supported while tachy knows no
  /// intrinsics for the model (none of the model figures carries them yet).
  void async_point_at_pixel(double u_px, double v_px, double ray_length_m, hal::Timeout timeout,
                            hal::Handler<hal::BasePoint> handler) override;
  void async_stop(hal::Handler<hal::Done> handler) override;

  const RpcChannel& channel() const { return *channel_; }
  /// The identity read on the current connection, if any.
  const std::optional<InstrumentIdentity>& identity() const { return identity_; }
  /// Link state changes, with a reason (for the daemon's log).
  std::function<void(LinkState, const std::string&)> on_link_state;

 private:
  enum class OpKind { info, angles, move, measure, laser };
  struct ActiveOp {
    std::uint64_t id = 0;
    OpKind kind = OpKind::info;
    std::chrono::steady_clock::time_point deadline;
    std::function<void(hal::Error)> abort;
    std::optional<CallId> call;  ///< the RPC in flight for it
  };
  template <typename T>
  using Op = boost::asio::awaitable<hal::Result<T>>;

  template <typename T, typename Body>
  void run(OpKind kind, hal::Timeout timeout, hal::Handler<T> handler, Body body);
  void abort_op(hal::Error error);
  bool current(std::uint64_t op) const { return op_ && op_->id == op; }

  /// One RPC for operation `op` (0: stop's own, with `deadline`);
  /// `instrument_wait` as CallRequest::instrument_wait.
  Op<Reply> call(std::uint64_t op, const Rpc& rpc, std::vector<Param> params, CallClass call_class,
                 std::chrono::steady_clock::time_point deadline = {},
                 std::chrono::milliseconds instrument_wait = std::chrono::milliseconds(0));
  Op<InstrumentIdentity> ensure_identity(std::uint64_t op);
  Op<hal::Angles> read_angles(std::uint64_t op);
  /// Per-connection settings: the AUT tolerance and positioning timeout.
  Op<bool> prepare_connection(std::uint64_t op, const InstrumentIdentity& id);
  void trace_note(const std::string& text);

  Op<hal::InstrumentInfo> do_info(std::uint64_t op);
  Op<hal::Angles> do_angles(std::uint64_t op);
  Op<hal::MoveResult> do_move(std::uint64_t op, double hz_rad, double v_rad);
  Op<hal::MoveResult> do_change_face(std::uint64_t op);
  /// One AUT positioning RPC (MakePositioning, ChangeFace): identity,
  /// motorisation, connection settings, 8704 as timeout; its duration.
  Op<std::chrono::duration<double>> do_positioning(std::uint64_t op, const Rpc& rpc, std::vector<Param> request);
  Op<hal::Measurement> do_measure(std::uint64_t op, hal::EdmMode mode);
  Op<hal::Done> do_laser(std::uint64_t op, bool on);
  Op<hal::BasePoint> do_point_at_distance(std::uint64_t op, double distance_m);
  Op<hal::Done> do_stop(std::optional<OpKind> stopped);

  boost::asio::any_io_executor executor_;
  GeoComOptions options_;
  std::unique_ptr<TraceSink> owned_trace_;  ///< outlives the channel that writes to it
  TraceSink* trace_ = nullptr;
  std::unique_ptr<RpcChannel> channel_;
  hal::SteadyClock clock_;
  boost::asio::steady_timer op_timer_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);

  std::optional<ActiveOp> op_;
  std::uint64_t next_op_ = 0;
  std::optional<InstrumentIdentity> identity_;
  std::uint64_t identity_connection_ = 0;  ///< channel connection the identity belongs to
  std::uint64_t prepared_connection_ = 0;  ///< connection the per-connection settings were sent on
  std::optional<hal::EdmMode> edm_mode_set_;  ///< program set on prepared_connection_
  /// What the instrument was told on prepared_connection_ (AUT_SetTimeout);
  /// unset when it did not take it: then it may use anything up to 60 s.
  std::optional<std::chrono::milliseconds> positioning_timeout_;
  bool target_type_set_ = false;
  bool angle5_unavailable_ = false;    ///< TMC_GetAngle5 answered 3081: use TMC_GetAngle1
  bool full_meas_unavailable_ = false; ///< TMC_GetFullMeas answered 3081: use TMC_GetSimpleMea
};

}  // namespace tachy::geocom
