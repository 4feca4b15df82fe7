// SPDX-License-Identifier: Apache-2.0
// tachy-lab model-check: the points tachyd reports against the simulator's
// truth, without and with the instrument model calibrate.dh installed.
//
// tachyd runs as a child process on a noise-free copy of --profile (no
// encoder, servo or EDM noise, so that what remains is the geometry; --noise
// keeps the profile's noise). It runs calibrate.dh {install: true} in the lab
// scene, then is restarted on the same state directory (the model must come
// back from its file) in the lab scene and in a far box (walls 100 m from the
// station, floor and ceiling 8 m below and above it). In each it measures a
// grid of directions with instrument.move and instrument.measure, once with
// the identity model (instrument.model.set) and once with the calibrated one.
// The truth of a shot is the simulator's EDM beam where the servo really
// stopped (sim.truth's pointing), at the distance the EDM measured (its own
// noise along the beam is not counted): IP_DIST of the true kinematics. The
// aim error is the angle between that true beam and the direction asked.
//
// The stated uncertainty of a corrected point is checked against the same
// truth: the reading's own covariance (instrument.info's angle σ on Hz and V,
// through the installed chain's Jacobian with respect to the reading; the
// EDM's σ is left out as the truth takes the measured distance) with and
// without the model's own term (the measurement's model_covariance). The
// coverage is the share of error components within 2σ of their stated
// variance (95.4 % for a correct Gaussian statement). One calibration makes
// one model error, common to every shot, so the shots of one run are not
// independent draws of it.
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "lab_command.hpp"
#include "tachy/child_process/child_process.hpp"
#include "tachy/core/instrument_model_document.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/geometry/spherical.hpp"
#include "tachy/protocol_client/client.hpp"
#include "tachy/sim_hal/instrument_api.hpp"
#include "tachy/sim_hal/instrument_profile.hpp"

namespace tachy::lab {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using protocol_client::CallError;
using protocol_client::Client;
using protocol_client::TransportError;

struct Options {
  std::string tachyd;  ///< empty: beside tachy-lab
  std::string profile = "exemplary-dh";
  int samples_per_joint = 15;
  bool noise = false;
  bool json = false;
};

nlohmann::json must(const protocol_client::CallResult& result, const std::string& what) {
  if (const auto* value = std::get_if<nlohmann::json>(&result)) return *value;
  if (const auto* error = std::get_if<CallError>(&result)) throw std::runtime_error(what + ": " + error->message);
  throw std::runtime_error(what + ": " + std::get<TransportError>(result).message);
}

/// A closed box of 12 inward triangles, half sizes (hx, hy) and z from z0 to z1, as OBJ text.
std::string box_obj(double hx, double hy, double z0, double z1) {
  std::string out = "# far box for tachy-lab model-check\n";
  for (double z : {z0, z1}) {
    for (const auto& [x, y] : {std::pair{-hx, -hy}, {hx, -hy}, {hx, hy}, {-hx, hy}}) {
      out += fmt::format("v {} {} {}\n", x, y, z);
    }
  }
  // Vertices 1-4 the floor, 5-8 the ceiling (counter-clockwise seen from above).
  const int faces[12][3] = {{1, 3, 2}, {1, 4, 3}, {5, 6, 7}, {5, 7, 8}, {1, 2, 6}, {1, 6, 5},
                            {2, 3, 7}, {2, 7, 6}, {3, 4, 8}, {3, 8, 7}, {4, 1, 5}, {4, 5, 8}};
  for (const auto& f : faces) out += fmt::format("f {} {} {}\n", f[0], f[1], f[2]);
  return out;
}

/// tachyd on `scene` with the study's profile and a state directory.
class Daemon {
 public:
  Daemon(const fs::path& tachyd, const fs::path& dir, const std::string& profile, const std::string& scene,
         const std::string& log_name)
      : process_(tachyd,
                 {"--hal", "sim", "--listen", "127.0.0.1:0", "--journal", dir.string(), "--profile", profile, "--scene",
                  scene},
                 dir / log_name) {
    const auto port = child_process::wait_for_tachyd_port(process_, 20s);
    if (!port) throw std::runtime_error("tachyd did not start: " + process_.log_text());
    auto connected = Client::connect("127.0.0.1", *port, 10s);
    if (auto* error = std::get_if<TransportError>(&connected)) throw std::runtime_error(error->message);
    client_ = std::move(std::get<std::unique_ptr<Client>>(connected));
    must(client_->call("control.acquire"), "control.acquire");
  }
  ~Daemon() {
    client_.reset();
    process_.stop();
  }
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;
  Client& client() { return *client_; }

 private:
  child_process::ChildProcess process_;
  std::unique_ptr<Client> client_;
};

struct Band {
  const char* name;
  double max_distance_m;
};
constexpr Band kBands[] = {{"d <= 10 m", 10.0 + 1e-9}, {"10 m < d <= 30 m", 30.0}, {"90 m < d <= 120 m", 120.0}};
constexpr int kBandCount = 3;

struct Tally {
  int shots[kBandCount] = {};
  double max_error_m[kBandCount] = {};
  /// Error components within 2σ: of the reading's covariance alone, and with the model's term.
  int covered_reading[kBandCount] = {};
  int covered_with_model[kBandCount] = {};
  double max_model_sigma_m[kBandCount] = {};
  double min_distance_m[kBandCount] = {1e9, 1e9, 1e9};
  double max_distance_m[kBandCount] = {};
  double max_aim_error_rad = 0.0;
  int misses = 0;
};

int band_of(double d) {
  if (d <= kBands[0].max_distance_m) return 0;
  if (d <= kBands[1].max_distance_m) return 1;
  if (d > 90.0 && d <= kBands[2].max_distance_m) return 2;
  return -1;
}

std::vector<std::pair<double, double>> directions() {
  std::vector<std::pair<double, double>> out;
  for (int i = 0; i < 12; ++i) {
    for (double v_deg : {3.0, 20.0, 45.0, 70.0, 80.0, 88.0, 90.0, 95.0, 110.0, 135.0}) {
      out.emplace_back(geometry::rad_from_deg(30.0 * i + 5.0), geometry::rad_from_deg(v_deg));
    }
  }
  return out;
}

/// The reading's own covariance of a corrected point: σ² on Hz and V through
/// the model's Jacobian (central differences; the chain is smooth).
Eigen::Matrix3d reading_covariance(const core::InstrumentModel& model, double hz, double v, double d,
                                   double angle_sigma_rad) {
  constexpr double h = 1e-7;
  Eigen::Matrix<double, 3, 2> J;
  J.col(0) = (model.point({hz + h, v, d}) - model.point({hz - h, v, d})) / (2 * h);
  J.col(1) = (model.point({hz, v + h, d}) - model.point({hz, v - h, d})) / (2 * h);
  return angle_sigma_rad * angle_sigma_rad * J * J.transpose();
}

Eigen::Matrix3d matrix_json(const nlohmann::json& rows) {
  Eigen::Matrix3d out;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) out(r, c) = rows[r][c].get<double>();
  }
  return out;
}

void measure_grid(Client& client, const sim_hal::InstrumentApi& api, const core::InstalledModel& installed,
                  double angle_sigma_rad, Tally& tally) {
  for (const auto& [hz, v] : directions()) {
    must(client.call("instrument.move", {{"hz", hz}, {"v", v}}), "instrument.move");
    const auto shot = client.call("instrument.measure");
    if (!std::holds_alternative<nlohmann::json>(shot)) {
      ++tally.misses;
      continue;
    }
    const auto& m = std::get<nlohmann::json>(shot);
    const auto truth = must(client.call("sim.truth"), "sim.truth");
    const geometry::JointAngles q_true{truth["pointing"]["hz"].get<double>(), truth["pointing"]["v"].get<double>()};
    const double d = m["d"].get<double>();
    const Eigen::Vector3d p_true = api.ip_dist(q_true, d);
    const Eigen::Vector3d p(m["point"]["x"].get<double>(), m["point"]["y"].get<double>(),
                            m["point"]["z"].get<double>());
    const Eigen::Vector3d beam = (api.ip_dist(q_true, 2.0) - api.ip_dist(q_true, 1.0)).normalized();
    const Eigen::Vector3d asked = geometry::direction_from_angles(hz, v);
    tally.max_aim_error_rad = std::max(tally.max_aim_error_rad, std::atan2(beam.cross(asked).norm(), beam.dot(asked)));
    const int band = band_of(d);
    if (band < 0) continue;
    ++tally.shots[band];
    tally.max_error_m[band] = std::max(tally.max_error_m[band], (p - p_true).norm());
    const Eigen::Matrix3d reading =
        reading_covariance(installed.model, m["hz"].get<double>(), m["v"].get<double>(), d, angle_sigma_rad);
    const Eigen::Matrix3d model = matrix_json(m["model_covariance"]);
    tally.max_model_sigma_m[band] = std::max(tally.max_model_sigma_m[band], m["model_sigma_m"].get<double>());
    for (int k = 0; k < 3; ++k) {
      const double e = std::abs(p[k] - p_true[k]);
      tally.covered_reading[band] += e <= 2 * std::sqrt(reading(k, k)) ? 1 : 0;
      tally.covered_with_model[band] += e <= 2 * std::sqrt(reading(k, k) + model(k, k)) ? 1 : 0;
    }
    tally.min_distance_m[band] = std::min(tally.min_distance_m[band], d);
    tally.max_distance_m[band] = std::max(tally.max_distance_m[band], d);
  }
}

void merge(Tally& into, const Tally& from) {
  for (int b = 0; b < kBandCount; ++b) {
    into.shots[b] += from.shots[b];
    into.max_error_m[b] = std::max(into.max_error_m[b], from.max_error_m[b]);
    into.covered_reading[b] += from.covered_reading[b];
    into.covered_with_model[b] += from.covered_with_model[b];
    into.max_model_sigma_m[b] = std::max(into.max_model_sigma_m[b], from.max_model_sigma_m[b]);
    into.min_distance_m[b] = std::min(into.min_distance_m[b], from.min_distance_m[b]);
    into.max_distance_m[b] = std::max(into.max_distance_m[b], from.max_distance_m[b]);
  }
  into.max_aim_error_rad = std::max(into.max_aim_error_rad, from.max_aim_error_rad);
  into.misses += from.misses;
}

/// Share of a band's error components (three per shot) within 2σ.
double coverage(int covered, int shots) { return shots > 0 ? covered / (3.0 * shots) : 0.0; }

nlohmann::json tally_json(const Tally& t) {
  nlohmann::json bands = nlohmann::json::array();
  for (int b = 0; b < kBandCount; ++b) {
    bands.push_back({{"band", kBands[b].name},
                     {"shots", t.shots[b]},
                     {"min_distance_m", t.shots[b] ? t.min_distance_m[b] : 0.0},
                     {"max_distance_m", t.max_distance_m[b]},
                     {"max_error_m", t.max_error_m[b]},
                     {"coverage_2sigma_reading", coverage(t.covered_reading[b], t.shots[b])},
                     {"coverage_2sigma_with_model", coverage(t.covered_with_model[b], t.shots[b])},
                     {"max_model_sigma_m", t.max_model_sigma_m[b]}});
  }
  return {{"bands", bands}, {"max_aim_error_rad", t.max_aim_error_rad}, {"misses", t.misses}};
}

int run(const Options& options) {
  const fs::path tachyd =
      options.tachyd.empty() ? fs::read_symlink("/proc/self/exe").parent_path() / "tachyd" : fs::path(options.tachyd);
  const fs::path dir = fs::temp_directory_path() / fmt::format("tachy-model-check-{}", getpid());
  fs::remove_all(dir);
  fs::create_directories(dir);
  sim_hal::InstrumentProfile base = sim_hal::resolve_profile(options.profile);
  nlohmann::json profile_json = {{"base", options.profile}, {"name", base.name}};
  if (!options.noise) {
    profile_json["name"] = base.name + "-noise-free";
    profile_json["angles"] = {{"sensor_sigma_rad", 0.0}, {"actuator_sigma_rad", 0.0}};
    profile_json["edm"] = {{"u1_m", 0.0}, {"u2_ppm", 0.0}};
  }
  const fs::path profile_file = dir / "profile.json";
  std::ofstream(profile_file) << profile_json.dump(2);
  const fs::path far_scene = dir / "far_box.obj";
  std::ofstream(far_scene) << box_obj(100.0, 100.0, -8.0, 8.0);
  const sim_hal::InstrumentProfile profile = sim_hal::load_profile_file(profile_file);
  const sim_hal::InstrumentApi api(profile);

  nlohmann::json calibration;
  {
    Daemon daemon(tachyd, dir, profile_file.string(), "lab", "calibrate.log");
    const auto started = must(daemon.client().call("calibrate.dh", {{"samples_per_joint", options.samples_per_joint},
                                                                    {"cross_validation_hz_steps", 24},
                                                                    {"cross_validation_v_steps", 9},
                                                                    {"install", true}}),
                              "calibrate.dh");
    const auto job = started["job_id"];
    for (;;) {
      const auto status = must(daemon.client().call("job.status", {{"job_id", job}}), "job.status");
      if (status["state"] == "done") break;
      if (status["state"] != "queued" && status["state"] != "running") {
        throw std::runtime_error("calibrate.dh ended " + status.dump());
      }
      std::this_thread::sleep_for(20ms);
    }
    calibration = must(daemon.client().call("job.result", {{"job_id", job}}), "job.result");
  }
  Tally without, with;
  std::string model_id;
  for (const std::string& scene : {std::string("lab"), far_scene.string()}) {
    Daemon daemon(tachyd, dir, profile_file.string(), scene, "measure.log");
    const auto installed = must(daemon.client().call("instrument.model"), "instrument.model");
    if (installed["kind"] != "dh") throw std::runtime_error("the calibrated model did not survive the restart");
    model_id = installed["id"].get<std::string>();
    auto parsed = core::parse_model_document(installed.dump());
    if (auto* error = std::get_if<std::string>(&parsed)) throw std::runtime_error("instrument.model: " + *error);
    const auto& model = std::get<core::InstalledModel>(parsed);
    const double angle_sigma_rad =
        must(daemon.client().call("instrument.info"), "instrument.info")["figures"]["angle_sigma_rad"].get<double>();
    Tally t_with;
    measure_grid(daemon.client(), api, model, angle_sigma_rad, t_with);
    const auto dh = installed["dh"];
    must(daemon.client().call("instrument.model.set", {{"kind", "identity"}}), "instrument.model.set identity");
    Tally t_without;
    measure_grid(daemon.client(), api, core::identity_model(), angle_sigma_rad, t_without);
    // Leave the calibrated model installed for the next scene.
    nlohmann::json reinstall = {{"kind", "dh"}, {"dh", dh}};
    if (installed.contains("covariance")) reinstall["covariance"] = installed["covariance"];
    must(daemon.client().call("instrument.model.set", reinstall), "instrument.model.set dh");
    merge(with, t_with);
    merge(without, t_without);
  }
  fs::remove_all(dir);

  const double refined = calibration["errors"]["refined"]["estimation"]["method_b"]["compound"]["mean_m"].get<double>();
  if (options.json) {
    std::printf("%s\n", nlohmann::json{{"profile", profile.name},
                                       {"model_id", model_id},
                                       {"calibration_refined_error_m", refined},
                                       {"identity", tally_json(without)},
                                       {"installed", tally_json(with)}}
                            .dump(2)
                            .c_str());
    return 0;
  }
  std::printf("model-check: profile %s (%s), model %s from calibrate.dh (refined e_B %.2e m)\n", profile.name.c_str(),
              options.noise ? "with its noise" : "noise-free", model_id.c_str(), refined);
  std::printf("  %-20s %6s %17s %22s %22s\n", "distance band", "shots", "distances [m]", "max error identity [m]",
              "max error installed [m]");
  for (int b = 0; b < kBandCount; ++b) {
    std::printf("  %-20s %6d %8.2f-%-8.2f %22.3e %22.3e\n", kBands[b].name, with.shots[b],
                with.shots[b] ? with.min_distance_m[b] : 0.0, with.max_distance_m[b], without.max_error_m[b],
                with.max_error_m[b]);
  }
  std::printf("  stated 2-sigma coverage of the installed model's points (error components, 95.4 %% if right):\n");
  std::printf("  %-20s %18s %18s %18s\n", "distance band", "reading only", "with model term", "max model sigma [m]");
  for (int b = 0; b < kBandCount; ++b) {
    std::printf("  %-20s %17.1f%% %17.1f%% %18.3e\n", kBands[b].name,
                100 * coverage(with.covered_reading[b], with.shots[b]),
                100 * coverage(with.covered_with_model[b], with.shots[b]), with.max_model_sigma_m[b]);
  }
  std::printf("  max aim error (true beam vs direction asked): identity %.3e rad, installed %.3e rad\n",
              without.max_aim_error_rad, with.max_aim_error_rad);
  std::printf("  shots without a return: identity %d, installed %d\n", without.misses, with.misses);
  return 0;
}

const LabCommandRegistration kRegistration{
    LabCommand{"model-check",
               "points through tachyd against the simulator's truth, without and with the calibrate.dh model installed",
               [](CLI::App& sub) -> LabRun {
                 auto options = std::make_shared<Options>();
                 sub.add_option("--tachyd", options->tachyd, "tachyd binary (default: beside tachy-lab)");
                 sub.add_option("--profile", options->profile, "built-in profile name or JSON profile file")
                     ->capture_default_str();
                 sub.add_option("--samples", options->samples_per_joint, "calibrate.dh samples per joint sweep")
                     ->capture_default_str();
                 sub.add_flag("--noise", options->noise,
                              "keep the profile's encoder, servo and EDM noise (default: noise-free); the truth then "
                              "differs from a reading by the encoder noise");
                 sub.add_flag("--json", options->json, "print the result as JSON");
                 return [options] { return run(*options); };
               }}};

}  // namespace
}  // namespace tachy::lab
