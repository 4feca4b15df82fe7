// SPDX-License-Identifier: Apache-2.0
#include "tachy/sim_hal/sim_instrument.hpp"

#include <boost/asio/post.hpp>
#include <boost/asio/prefer.hpp>
#include <boost/asio/execution/outstanding_work.hpp>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <utility>

#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/point_transfer.hpp"
#include "tachy/sim_hal/camera_renderer.hpp"
#include "tachy/sim_hal/instrument_api.hpp"
#include "tachy/sim_hal/noise_model.hpp"
#include "tachy/sim_hal/profile_info.hpp"
#include "tachy/sim_hal/servo_motion.hpp"

namespace tachy::sim_hal {

namespace {

hal::Clock::duration to_clock(double seconds) {
  return std::chrono::round<hal::Clock::duration>(std::chrono::duration<double>(seconds));
}

hal::Error error(hal::ErrorCode code, std::string message) { return hal::Error{code, std::move(message), std::nullopt}; }

std::shared_ptr<const Scene> checked(std::shared_ptr<const Scene> scene) {
  if (!scene) throw std::invalid_argument("SimInstrument: scene is null");
  return scene;
}

}  // namespace

SimInstrument::SimInstrument(boost::asio::any_io_executor executor, std::shared_ptr<const Scene> scene,
                             InstrumentProfile profile, SimOptions options)
    : SimInstrument(executor, checked(scene), make_raycaster(scene), std::move(profile), std::move(options)) {}

SimInstrument::SimInstrument(boost::asio::any_io_executor executor, std::shared_ptr<const Scene> scene,
                             std::shared_ptr<const SceneRaycaster> raycaster, InstrumentProfile profile,
                             SimOptions options)
    : executor_(executor),
      scene_(checked(std::move(scene))),
      raycaster_(std::move(raycaster)),
      profile_(std::move(profile)),
      info_(profile_info(profile_)),
      edm_kinematics_(profile_.kinematics.tool_model(geometry::Tool::kEdm)),
      camera_kinematics_(profile_.kinematics.tool_model(geometry::Tool::kCamera)),
      beam_(profile_.edm),
      options_(std::move(options)),
      station_(options_.station.value_or(scene_->default_station)),
      T_world_instrument_(world_from_instrument(station_)),
      timer_(executor_) {
  if (!raycaster_) throw std::invalid_argument("SimInstrument: raycaster is null");
  if (!std::isfinite(options_.time_scale) || options_.time_scale < 0.0) {
    throw std::invalid_argument("SimInstrument: time_scale must be 0 (instant) or a positive factor");
  }
}

SimInstrument::~SimInstrument() { timer_.cancel(); }

void SimInstrument::set_station(const StationPose& station) {
  if (pending_) throw std::logic_error("SimInstrument::set_station: an operation is in flight");
  station_ = station;
  T_world_instrument_ = world_from_instrument(station_);
}

TruePointing SimInstrument::true_pointing() const {
  const geometry::JointAngles q{true_hz_rad_, true_v_rad_};
  TruePointing out;
  out.hz_rad = true_hz_rad_;
  out.v_rad = true_v_rad_;
  out.T_world_edm = T_world_instrument_ * geometry::tool_pose(edm_kinematics_, geometry::Tool::kEdm, q);
  out.T_world_camera = T_world_instrument_ * geometry::tool_pose(camera_kinematics_, geometry::Tool::kCamera, q);
  return out;
}

// --- operation plumbing --------------------------------------------------------

template <typename T>
void SimInstrument::post_result(hal::Handler<T> handler, hal::Result<T> result) {
  boost::asio::post(executor_, [handler = std::move(handler), result = std::move(result)]() mutable {
    handler(std::move(result));
  });
}

template <typename T>
bool SimInstrument::reject_if_unavailable(hal::Handler<T>& handler) {
  if (fault_ == SimFault::link_down) {
    post_result<T>(std::move(handler), error(hal::ErrorCode::link_down, "simulated link to the instrument is down"));
    return true;
  }
  if (pending_) {
    post_result<T>(std::move(handler),
                   error(hal::ErrorCode::busy, "the instrument is executing another operation"));
    return true;
  }
  return false;
}

template <typename T>
void SimInstrument::start(hal::Handler<T> handler, hal::Timeout timeout, double duration_s,
                          std::function<hal::Result<T>()> produce, std::optional<Slew> slew, Prepare prepare) {
  const double timeout_s = std::max(0.0, std::chrono::duration<double>(timeout).count());
  auto shared = std::make_shared<hal::Handler<T>>(std::move(handler));
  Pending p;
  p.id = ++next_id_;
  p.real_start = std::chrono::steady_clock::now();
  p.abort = [shared](hal::Error e) { (*shared)(std::move(e)); };
  const bool silent = fault_ == SimFault::stop_answering;
  if (silent || duration_s > timeout_s) {
    // The deadline passes first. A slew is cut off where the deadline finds
    // it; nothing else of the operation takes effect.
    p.duration_s = timeout_s;
    if (!silent) p.slew = slew;
    const std::string message =
        silent ? fmt::format("no answer within {} ms (simulated instrument stopped answering)", timeout.count())
               : fmt::format("operation needs {:.3f} s, more than its {} ms deadline", duration_s, timeout.count());
    p.complete = [this, shared, message, cut = p.slew, timeout_s] {
      if (cut) apply_partial_slew(*cut, timeout_s);
      (*shared)(error(hal::ErrorCode::timeout, message));
    };
    prepare = {};  // the deadline passes before the preparation would matter
  } else {
    p.duration_s = duration_s;
    p.slew = slew;
    p.complete = [shared, produce = std::move(produce)] { (*shared)(produce()); };
  }
  const std::uint64_t id = p.id;
  const double d = p.duration_s;
  pending_ = std::move(p);
  if (!prepare) {
    arm(id, d);
    return;
  }
  std::weak_ptr<int> alive = alive_;
  prepare([this, alive, id, d] {
    // A stop may have ended the operation while it was being prepared.
    if (alive.lock() && pending_ && pending_->id == id) arm(id, d);
  });
}

void SimInstrument::arm(std::uint64_t id, double duration_s) {
  std::weak_ptr<int> alive = alive_;
  if (options_.time_scale == 0.0) {
    boost::asio::post(executor_, [this, alive, id] {
      if (alive.lock()) finish(id);
    });
    return;
  }
  timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(duration_s / options_.time_scale)));
  timer_.async_wait([this, alive, id](const boost::system::error_code& ec) {
    if (ec || !alive.lock()) return;
    finish(id);
  });
}

void SimInstrument::finish(std::uint64_t id) {
  // A stale completion (its operation was stopped) finds another id or none.
  if (!pending_ || pending_->id != id) return;
  Pending p = std::move(*pending_);
  pending_.reset();
  clock_.advance(to_clock(p.duration_s));
  p.complete();
}

void SimInstrument::apply_partial_slew(const Slew& slew, double elapsed_s) {
  true_hz_rad_ = geometry::wrap_two_pi(slew.from_hz_rad + axis_travel_at(profile_.servo.hz, slew.d_hz_rad, elapsed_s));
  true_v_rad_ = geometry::wrap_two_pi(slew.from_v_rad + axis_travel_at(profile_.servo.v, slew.d_v_rad, elapsed_s));
}

// --- physics -------------------------------------------------------------------

hal::Angles SimInstrument::read_encoders(std::uint64_t index) const {
  const GumUncertainty u{profile_.angles.sensor_sigma_rad, 0.0};
  NoiseSource hz_noise(options_.seed, index, NoiseStream::hz_sensor);
  NoiseSource v_noise(options_.seed, index, NoiseStream::v_sensor);
  hal::Angles a;
  a.hz_rad = geometry::wrap_two_pi(noisy_reading(true_hz_rad_, u, hz_noise));
  a.v_rad = geometry::wrap_two_pi(noisy_reading(true_v_rad_, u, v_noise));
  a.time = clock_.now();
  return a;
}

hal::Result<hal::Measurement> SimInstrument::shoot(hal::EdmMode mode, std::uint64_t index) {
  const TruePointing pose = true_pointing();
  const Eigen::Vector3d axis = pose.T_world_edm.linear().col(2);
  const BeamFrame frame = beam_frame(pose.T_world_edm.translation(), axis, true_hz_rad_ + station_.heading_rad);
  const BeamReturn ret = beam_.shoot(*raycaster_, frame);
  last_beam_ = ret;
  const auto& edm = profile_.edm;
  switch (ret.outcome) {
    case BeamOutcome::ok: break;
    case BeamOutcome::no_return:
      return error(hal::ErrorCode::no_target, "no EDM return: the beam hit nothing (open sky)");
    case BeamOutcome::too_weak:
      return error(hal::ErrorCode::no_target,
                   fmt::format("EDM return too weak: energy {:.3g} below the threshold {:.3g}", ret.energy,
                               edm.min_return_energy));
    case BeamOutcome::out_of_range:
      return error(hal::ErrorCode::no_target,
                   fmt::format("EDM distance {:.3f} m outside the range [{:.3f}, {:.3f}] m", ret.distance_m,
                               edm.min_range_m, edm.max_range_m));
  }
  const EdmModeSpec& spec = edm.mode(mode);
  const double u_c = spec.noise_factor * combined_uncertainty({edm.u1_m, edm.u2_ppm * 1e-6}, ret.distance_m);
  double distance_m = ret.distance_m;
  if (u_c > 0.0) {
    NoiseSource noise(options_.seed, index, NoiseStream::edm);
    double sum = 0.0;
    for (int s = 0; s < spec.shots; ++s) sum += noise.next_standard_normal();
    distance_m += u_c * sum / spec.shots;
  }
  hal::Measurement m;
  const hal::Angles angles = read_encoders(index);
  m.hz_rad = angles.hz_rad;
  m.v_rad = angles.v_rad;
  m.distance_m = distance_m;
  m.mode = mode;
  m.time = angles.time;
  m.instrument_duration = std::chrono::duration<double>(spec.time_s);
  if (ret.energy < edm.weak_return_energy) m.flags |= hal::quality::kWeakSignal;
  // A real EDM never reports a negative or non-finite distance; a profile's
  // noise can produce one (a σ far above the distance), and it must fail as
  // the instrument's error, not later as a record the journal refuses.
  if (!std::isfinite(m.distance_m) || m.distance_m < 0.0 || !std::isfinite(m.hz_rad) || !std::isfinite(m.v_rad)) {
    return error(hal::ErrorCode::instrument_fault,
                 fmt::format("EDM reading unusable: distance {} m (noise σ {:.3g} m on {:.3f} m), angles {}, {} rad",
                             m.distance_m, u_c, ret.distance_m, m.hz_rad, m.v_rad));
  }
  return m;
}

SimInstrument::CaptureSnapshot SimInstrument::capture_snapshot(std::uint64_t index) const {
  const TruePointing pose = true_pointing();
  CaptureSnapshot snapshot;
  RenderRequest& request = snapshot.request;
  request.T_world_camera = pose.T_world_camera;
  request.intrinsics = profile_.camera.intrinsics;
  request.light_world = T_world_instrument_.translation();
  request.ambient = profile_.camera.ambient;
  if (laser_on_) {
    request.laser_beam = &beam_;  // not changed while an operation is in flight
    request.laser_frame = beam_frame(pose.T_world_edm.translation(), pose.T_world_edm.linear().col(2),
                                     true_hz_rad_ + station_.heading_rad);
  }
  hal::CameraImage& image = snapshot.frame;
  image.width_px = request.intrinsics.width_px;
  image.height_px = request.intrinsics.height_px;
  image.intrinsics = request.intrinsics;
  image.pointing = read_encoders(index);
  return snapshot;
}

// --- operations ----------------------------------------------------------------

void SimInstrument::async_info(hal::Timeout timeout, hal::Handler<hal::InstrumentInfo> handler) {
  if (reject_if_unavailable(handler)) return;
  start<hal::InstrumentInfo>(std::move(handler), timeout, profile_.timing.query_s,
                             [this]() -> hal::Result<hal::InstrumentInfo> { return info_; });
}

void SimInstrument::async_angles(hal::Timeout timeout, hal::Handler<hal::Angles> handler) {
  if (reject_if_unavailable(handler)) return;
  const std::uint64_t index = next_index_++;
  start<hal::Angles>(std::move(handler), timeout, profile_.timing.query_s,
                     [this, index]() -> hal::Result<hal::Angles> { return read_encoders(index); });
}

void SimInstrument::async_move_to(double hz_rad, double v_rad, hal::Timeout timeout,
                                  hal::Handler<hal::MoveResult> handler) {
  if (!std::isfinite(hz_rad) || !std::isfinite(v_rad)) {
    post_result<hal::MoveResult>(std::move(handler),
                                 error(hal::ErrorCode::out_of_range, "move_to: angles must be finite"));
    return;
  }
  if (reject_if_unavailable(handler)) return;
  const std::uint64_t index = next_index_++;
  slew_to(hz_rad, v_rad, index, timeout, std::move(handler));
}

void SimInstrument::async_change_face(hal::Timeout timeout, hal::Handler<hal::MoveResult> handler) {
  if (reject_if_unavailable(handler)) return;
  const std::uint64_t index = next_index_++;
  // The instrument commands its own encoders to the other face of where the
  // axes are; the profile's kinematics then gives that pose its true line of
  // sight, so the face II shot carries the profile's collimation and index
  // errors with the opposite sign.
  slew_to(geometry::wrap_two_pi(true_hz_rad_ + geometry::kPi), geometry::kTwoPi - true_v_rad_, index, timeout,
          std::move(handler));
}

void SimInstrument::slew_to(double hz_rad, double v_rad, std::uint64_t index, hal::Timeout timeout,
                            hal::Handler<hal::MoveResult> handler) {
  if (fault_ == SimFault::motor_error) {
    start<hal::MoveResult>(std::move(handler), timeout, profile_.timing.query_s, []() -> hal::Result<hal::MoveResult> {
      return error(hal::ErrorCode::motor_error, "simulated servo fault: the axes did not move");
    });
    return;
  }
  // Fig. 4.7: the servo stops off the commanded angle by its actuator error.
  const GumUncertainty actuator{profile_.angles.actuator_sigma_rad, 0.0};
  NoiseSource hz_noise(options_.seed, index, NoiseStream::hz_actuator);
  NoiseSource v_noise(options_.seed, index, NoiseStream::v_actuator);
  const double target_hz = geometry::wrap_two_pi(noisy_reading(hz_rad, actuator, hz_noise));
  const double target_v = geometry::wrap_two_pi(noisy_reading(v_rad, actuator, v_noise));
  const Slew slew{true_hz_rad_, true_v_rad_, geometry::angle_difference(target_hz, true_hz_rad_),
                  geometry::angle_difference(target_v, true_v_rad_)};
  const double duration_s = hal::slew_time_s(profile_.servo, slew.d_hz_rad, slew.d_v_rad);
  start<hal::MoveResult>(
      std::move(handler), timeout, duration_s,
      [this, index, target_hz, target_v, duration_s]() -> hal::Result<hal::MoveResult> {
        true_hz_rad_ = target_hz;
        true_v_rad_ = target_v;
        hal::MoveResult r;
        r.reached = read_encoders(index);
        r.instrument_duration = std::chrono::duration<double>(duration_s);
        return r;
      },
      slew);
}

void SimInstrument::async_measure(hal::EdmMode mode, hal::Timeout timeout, hal::Handler<hal::Measurement> handler) {
  if (reject_if_unavailable(handler)) return;
  const std::uint64_t index = next_index_++;
  start<hal::Measurement>(std::move(handler), timeout, profile_.edm.mode(mode).time_s,
                          [this, mode, index]() { return shoot(mode, index); });
}

void SimInstrument::async_laser(bool on, hal::Timeout timeout, hal::Handler<hal::Done> handler) {
  if (reject_if_unavailable(handler)) return;
  start<hal::Done>(std::move(handler), timeout, profile_.timing.laser_s, [this, on]() -> hal::Result<hal::Done> {
    laser_on_ = on;
    return hal::Done{};
  });
}

void SimInstrument::async_capture(hal::Timeout timeout, hal::Handler<hal::CameraImage> handler) {
  if (!profile_.camera.enabled) {
    post_result<hal::CameraImage>(std::move(handler),
                                  error(hal::ErrorCode::not_supported, "this instrument profile has no camera"));
    return;
  }
  if (reject_if_unavailable(handler)) return;
  const std::uint64_t index = next_index_++;
  // The render (about 0.14 µs a pixel: 9.6 s for 8192 × 8192) runs on the
  // render thread from a snapshot taken now, so the io executor keeps
  // answering (instrument.stop above all); the capture's simulated time
  // starts once the pixels are there.
  auto image = std::make_shared<hal::CameraImage>();
  Prepare render = [this, image, snapshot = capture_snapshot(index)](std::function<void()> ready) mutable {
    auto back = boost::asio::prefer(executor_, boost::asio::execution::outstanding_work.tracked);
    boost::asio::post(render_thread_, [raycaster = raycaster_, image, snapshot = std::move(snapshot),
                                       ready = std::move(ready), back]() mutable {
      snapshot.frame.pixels = render_greyscale(*raycaster, snapshot.request);
      boost::asio::post(back, [image, frame = std::move(snapshot.frame), ready = std::move(ready)]() mutable {
        *image = std::move(frame);
        ready();
      });
    });
  };
  start<hal::CameraImage>(
      std::move(handler), timeout, profile_.camera.capture_time_s,
      [image]() -> hal::Result<hal::CameraImage> { return std::move(*image); }, std::nullopt, std::move(render));
}

namespace {

hal::BasePoint base_point(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }

}  // namespace

void SimInstrument::async_point_at_distance(double distance_m, hal::Timeout timeout,
                                            hal::Handler<hal::BasePoint> handler) {
  if (!std::isfinite(distance_m)) {
    post_result<hal::BasePoint>(std::move(handler),
                                error(hal::ErrorCode::out_of_range, "point_at_distance: the distance must be finite"));
    return;
  }
  if (reject_if_unavailable(handler)) return;
  start<hal::BasePoint>(std::move(handler), timeout, profile_.timing.query_s,
                        [this, distance_m]() -> hal::Result<hal::BasePoint> {
                          const geometry::JointAngles q{true_hz_rad_, true_v_rad_};
                          return base_point(geometry::point_from_distance(edm_kinematics_, q, distance_m));
                        });
}

void SimInstrument::async_point_at_pixel(double u_px, double v_px, double ray_length_m, hal::Timeout timeout,
                                         hal::Handler<hal::BasePoint> handler) {
  if (!profile_.camera.enabled) {
    post_result<hal::BasePoint>(std::move(handler),
                                error(hal::ErrorCode::not_supported, "this instrument profile has no camera"));
    return;
  }
  if (!std::isfinite(u_px) || !std::isfinite(v_px) || !std::isfinite(ray_length_m)) {
    post_result<hal::BasePoint>(std::move(handler), error(hal::ErrorCode::out_of_range,
                                                          "point_at_pixel: pixel and ray length must be finite"));
    return;
  }
  if (reject_if_unavailable(handler)) return;
  start<hal::BasePoint>(std::move(handler), timeout, profile_.timing.query_s,
                        [this, u_px, v_px, ray_length_m]() -> hal::Result<hal::BasePoint> {
                          const geometry::JointAngles q{true_hz_rad_, true_v_rad_};
                          return base_point(geometry::point_from_pixel(camera_kinematics_,
                                                                       camera_model(profile_.camera), q,
                                                                       Eigen::Vector2d(u_px, v_px), ray_length_m));
                        });
}

void SimInstrument::async_stop(hal::Handler<hal::Done> handler) {
  if (fault_ == SimFault::link_down) {
    post_result<hal::Done>(std::move(handler), error(hal::ErrorCode::link_down, "simulated link to the instrument is down"));
    return;
  }
  if (pending_) {
    Pending p = std::move(*pending_);
    pending_.reset();
    timer_.cancel();
    // Instant mode delivers nothing before the completion, so a stop finds
    // the operation at its start; paced mode finds it part-way.
    double elapsed_s = 0.0;
    if (options_.time_scale > 0.0) {
      const double real_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - p.real_start).count();
      elapsed_s = std::min(real_s * options_.time_scale, p.duration_s);
    }
    if (p.slew) apply_partial_slew(*p.slew, elapsed_s);
    clock_.advance(to_clock(elapsed_s));
    boost::asio::post(executor_, [abort = std::move(p.abort)] {
      abort(error(hal::ErrorCode::cancelled, "stopped by stop()"));
    });
  }
  // Posted after the cancellation, so the caller sees that first.
  post_result<hal::Done>(std::move(handler), hal::Done{});
}

}  // namespace tachy::sim_hal
