// SPDX-License-Identifier: Apache-2.0
// The simulated total station: hal::Instrument on a scene, deterministic for a
// seed. It keeps every rule of hal/instrument.hpp: completions are posted to
// the executor (never called inline), one operation at a time (a second gets
// busy), every operation has a deadline, and stop() cancels the one in flight.
//
// Time runs on a VirtualClock. Instant mode (time_scale = 0, the default):
// completions are posted at once and virtual time jumps by the operation's
// simulated duration. Paced mode (time_scale > 0): a completion is delivered
// after duration / time_scale of real time by a steady_timer, and virtual time
// advances by the full duration when it is; time_scale = 1 is real time.
//
// Physics: the axes are where the servo stopped them (commanded angle plus
// the actuator's pointing error, thesis fig. 4.7); the encoders read that
// true position plus sensor noise; the EDM shoots its beam (edm_beam.hpp)
// along the true line of sight given by the profile's kinematics and adds
// GUM noise (eqn. 4.13). Every random draw depends only on (seed, index of
// the operation, stream), so a run replays exactly.
#pragma once

#include <Eigen/Geometry>
#include <boost/asio/any_io_executor.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/thread_pool.hpp>
#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>

#include "tachy/hal/instrument.hpp"
#include "tachy/sim_hal/camera_renderer.hpp"
#include "tachy/sim_hal/edm_beam.hpp"
#include "tachy/sim_hal/instrument_profile.hpp"
#include "tachy/sim_hal/scene.hpp"
#include "tachy/sim_hal/scene_raycaster.hpp"
#include "tachy/sim_hal/virtual_clock.hpp"

namespace tachy::sim_hal {

struct SimOptions {
  std::uint64_t seed = 1;
  double time_scale = 0.0;  ///< 0 = instant; > 0 = paced, 1 = real time
  /// Where the instrument stands; the scene's default station when unset.
  std::optional<StationPose> station = std::nullopt;
};

/// Faults a test can inject. They stay until cleared with SimFault::none.
enum class SimFault {
  none,
  stop_answering,  ///< no operation but stop() completes; each times out at its deadline
  motor_error,     ///< move_to fails with motor_error; the axes do not move
  link_down,       ///< every operation, stop() included, fails with link_down
};

/// Read-only ground truth for tests, demos and the sim.* protocol methods.
struct TruePointing {
  double hz_rad = 0.0;                                               ///< true joint angle φ (Hz axis), [0, 2π)
  double v_rad = 0.0;                                                ///< true joint angle θ (V axis), [0, 2π)
  Eigen::Isometry3d T_world_edm = Eigen::Isometry3d::Identity();     ///< beam along +z
  Eigen::Isometry3d T_world_camera = Eigen::Isometry3d::Identity();  ///< z optical axis, x u, y v
};

class SimInstrument final : public hal::Instrument {
 public:
  /// Throws std::invalid_argument for a null scene or raycaster, a negative or
  /// non-finite time_scale, an EDM spec the beam model rejects, or a figure
  /// hal::check_instrument_info rejects (profile_info.hpp).
  SimInstrument(boost::asio::any_io_executor executor, std::shared_ptr<const Scene> scene, InstrumentProfile profile,
                SimOptions options = {});
  /// With a raycaster of the caller's choosing (shared between instruments).
  SimInstrument(boost::asio::any_io_executor executor, std::shared_ptr<const Scene> scene,
                std::shared_ptr<const SceneRaycaster> raycaster, InstrumentProfile profile, SimOptions options = {});
  ~SimInstrument() override;
  SimInstrument(const SimInstrument&) = delete;
  SimInstrument& operator=(const SimInstrument&) = delete;

  // hal::Instrument
  const hal::Clock& clock() const override { return clock_; }
  void async_info(hal::Timeout timeout, hal::Handler<hal::InstrumentInfo> handler) override;
  void async_angles(hal::Timeout timeout, hal::Handler<hal::Angles> handler) override;
  void async_move_to(double hz_rad, double v_rad, hal::Timeout timeout, hal::Handler<hal::MoveResult> handler) override;
  /// Commands (Hz + π, 2π − V) of the true axis position: the slew of a
  /// positioning, with the actuator's pointing error, in the profile's time.
  void async_change_face(hal::Timeout timeout, hal::Handler<hal::MoveResult> handler) override;
  void async_measure(hal::EdmMode mode, hal::Timeout timeout, hal::Handler<hal::Measurement> handler) override;
  void async_laser(bool on, hal::Timeout timeout, hal::Handler<hal::Done> handler) override;
  void async_capture(hal::Timeout timeout, hal::Handler<hal::CameraImage> handler) override;
  /// IP_DIST and IP_IMG of the profile's kinematics at the true axis
  /// position (where the servo really stopped): the simulated instrument's
  /// knowledge of its own geometry (instrument_api.hpp).
  void async_point_at_distance(double distance_m, hal::Timeout timeout, hal::Handler<hal::BasePoint> handler) override;
  void async_point_at_pixel(double u_px, double v_px, double ray_length_m, hal::Timeout timeout,
                            hal::Handler<hal::BasePoint> handler) override;
  void async_stop(hal::Handler<hal::Done> handler) override;

  // Ground truth (never available on a real instrument).
  const StationPose& true_station() const { return station_; }
  TruePointing true_pointing() const;
  bool laser_on() const { return laser_on_; }
  bool busy() const { return pending_.has_value(); }
  const InstrumentProfile& profile() const { return profile_; }
  const Scene& scene() const { return *scene_; }
  const EdmBeam& beam() const { return beam_; }
  /// The beam return of the latest completed shot (noise-free physics).
  const std::optional<BeamReturn>& last_beam_return() const { return last_beam_; }

  /// Test hooks.
  void inject_fault(SimFault fault) { fault_ = fault; }
  /// Moves the station (e.g. for a re-setup). Throws std::logic_error while
  /// an operation is in flight.
  void set_station(const StationPose& station);
  /// The instrument's virtual clock, for advancing time between operations.
  VirtualClock& virtual_clock() { return clock_; }

 private:
  struct Slew {
    double from_hz_rad, from_v_rad, d_hz_rad, d_v_rad;
  };
  struct Pending {
    std::uint64_t id = 0;
    double duration_s = 0.0;                ///< simulated time until the completion fires
    std::function<void()> complete;         ///< after the clock advanced by duration_s
    std::function<void(hal::Error)> abort;  ///< stop(): delivers the error
    std::optional<Slew> slew;               ///< axes in motion, for a partial stop
    std::chrono::steady_clock::time_point real_start;
  };

  /// Work an operation does before its simulated duration starts (a camera
  /// render): it calls the given function, on the io executor, when done.
  using Prepare = std::function<void(std::function<void()> ready)>;

  template <typename T>
  void start(hal::Handler<T> handler, hal::Timeout timeout, double duration_s, std::function<hal::Result<T>()> produce,
             std::optional<Slew> slew = std::nullopt, Prepare prepare = {});
  template <typename T>
  bool reject_if_unavailable(hal::Handler<T>& handler);
  template <typename T>
  void post_result(hal::Handler<T> handler, hal::Result<T> result);
  /// A positioning to commanded joint angles (move_to, change_face).
  void slew_to(double hz_rad, double v_rad, std::uint64_t index, hal::Timeout timeout,
               hal::Handler<hal::MoveResult> handler);
  void arm(std::uint64_t id, double duration_s);
  void finish(std::uint64_t id);
  void apply_partial_slew(const Slew& slew, double elapsed_s);

  hal::Angles read_encoders(std::uint64_t index) const;
  hal::Result<hal::Measurement> shoot(hal::EdmMode mode, std::uint64_t index);
  /// What the camera sees now (pose, light, laser spot) and the image's
  /// frame without pixels: the snapshot a render works from.
  struct CaptureSnapshot {
    RenderRequest request;
    hal::CameraImage frame;
  };
  CaptureSnapshot capture_snapshot(std::uint64_t index) const;

  boost::asio::any_io_executor executor_;
  std::shared_ptr<const Scene> scene_;
  std::shared_ptr<const SceneRaycaster> raycaster_;
  InstrumentProfile profile_;
  hal::InstrumentInfo info_;             ///< profile_info(profile_)
  geometry::DhModel edm_kinematics_;     ///< profile_.kinematics.tool_model(kEdm)
  geometry::DhModel camera_kinematics_;  ///< and of kCamera
  EdmBeam beam_;
  SimOptions options_;
  StationPose station_;
  Eigen::Isometry3d T_world_instrument_;
  VirtualClock clock_;
  boost::asio::steady_timer timer_;
  std::shared_ptr<int> alive_ = std::make_shared<int>(0);

  double true_hz_rad_ = 0.0;
  double true_v_rad_ = geometry::kPi / 2;
  bool laser_on_ = false;
  SimFault fault_ = SimFault::none;
  std::uint64_t next_index_ = 0;  ///< operation index: the key of its random draws
  std::uint64_t next_id_ = 0;
  std::optional<Pending> pending_;
  std::optional<BeamReturn> last_beam_;
  /// Camera renders run here, off the io executor (an 8192² image takes
  /// seconds). Last member: destroyed first, it waits for a render in
  /// progress before what the render reads goes away.
  boost::asio::thread_pool render_thread_{1};
};

}  // namespace tachy::sim_hal
