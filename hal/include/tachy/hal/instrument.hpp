// SPDX-License-Identifier: Apache-2.0
// The instrument contract. The simulator (sim_hal) and the Leica GeoCOM driver
// (hal/geocom) implement it; the controller cannot tell them apart.
//
// Rules every implementation keeps:
//  - Operations are asynchronous and run on the daemon's single io_context.
//    The header carries no Asio so that pure code can name these types; an
//    implementation is constructed with the executor it posts completions to.
//  - Every handler is called exactly once, never from inside the async_* call
//    that started it (so a caller may start the next operation from a handler
//    without re-entrancy surprises).
//  - Every operation has a deadline. When it passes, the handler receives
//    ErrorCode::timeout and the implementation makes sure a late answer to that
//    operation can never be mistaken for the answer to a later one.
//  - The caller issues one operation at a time. A second call while one is in
//    flight completes with ErrorCode::busy — except async_stop, which may be
//    called at any time: it completes the operation in flight with
//    ErrorCode::cancelled first, stops the motors, then completes itself.
//  - Angles are radians, Hz in [0, 2π), distances metres. V is the zenith
//    angle of the telescope's own circle: in (0, π) in face I (the vertical
//    circle on the left as the observer sees it) and in (π, 2π) in face II,
//    the telescope transited and the alidade turned half a turn. A direction
//    of face I, (Hz, V), reads (Hz ± π, 2π − V) in face II; an ideal
//    instrument places the same point there, a real one differs by its
//    collimation and index errors (which a two-face mean cancels).
#pragma once

#include <chrono>
#include <functional>

#include "tachy/hal/clock.hpp"
#include "tachy/hal/result.hpp"
#include "tachy/hal/types.hpp"

namespace tachy::hal {

template <typename T>
using Handler = std::function<void(Result<T>)>;

/// How long an operation may take before it ends with ErrorCode::timeout.
using Timeout = std::chrono::milliseconds;

class Instrument {
 public:
  virtual ~Instrument() = default;

  /// The instrument's clock: virtual in the simulator, steady on hardware.
  virtual const Clock& clock() const = 0;

  virtual void async_info(Timeout timeout, Handler<InstrumentInfo> handler) = 0;

  /// Reads the angle encoders without moving.
  virtual void async_angles(Timeout timeout, Handler<Angles> handler) = 0;

  /// Turns both axes to (hz, v) and waits until they have settled.
  virtual void async_move_to(double hz_rad, double v_rad, Timeout timeout,
                             Handler<MoveResult> handler) = 0;

  /// Transits the telescope to the other face: from a reading (Hz, V) the
  /// axes turn to (Hz + π, 2π − V) as the instrument's own encoders place
  /// them, at slew speed, and settle; `reached` is the reading there. A
  /// positioning like async_move_to: the same deadline class, busy and
  /// stop rules (a stop leaves the axes where it found them).
  virtual void async_change_face(Timeout timeout, Handler<MoveResult> handler) = 0;

  /// One EDM shot along the current line of sight (with its angles).
  virtual void async_measure(EdmMode mode, Timeout timeout, Handler<Measurement> handler) = 0;

  /// Switches the visible laser pointer.
  virtual void async_laser(bool on, Timeout timeout, Handler<Done> handler) = 0;

  /// Captures a telescope camera image; ErrorCode::not_supported without a camera.
  virtual void async_capture(Timeout timeout, Handler<CameraImage> handler) = 0;

  /// IP_DIST (thesis Table 3.2, eqn. 3.5): the base-frame point at slope
  /// distance `distance_m` along the instrument's current line of sight, as
  /// the instrument's own model places it at its current physical pose (no
  /// shot is taken). ErrorCode::out_of_range for a distance that is not finite.
  virtual void async_point_at_distance(double distance_m, Timeout timeout, Handler<BasePoint> handler) = 0;

  /// IP_IMG (thesis Table 3.2, eqn. 3.6): the base-frame point at ray length
  /// `ray_length_m` on the view ray of pixel (u_px, v_px) of the telescope
  /// camera at the current pose. ErrorCode::not_supported without a camera;
  /// out_of_range for a pixel or length that is not finite.
  virtual void async_point_at_pixel(double u_px, double v_px, double ray_length_m, Timeout timeout,
                                    Handler<BasePoint> handler) = 0;

  /// Aborts the operation in flight (if any) and stops the motors.
  virtual void async_stop(Handler<Done> handler) = 0;
};

}  // namespace tachy::hal
