// SPDX-License-Identifier: Apache-2.0
// The instrument model on the controller end to end: installed by
// instrument.model.set and calibrate.dh {install: true}, applied to
// instrument.measure, the journal and instrument.move, kept across a restart,
// and a corrupt model file refused. The accuracy bound of the installed
// calibrate.dh model is checked against the simulator's truth (sim.truth's
// pointing and the true kinematics), in the lab scene and in a box whose walls
// stand 100 m from the station.
#include <doctest/doctest.h>
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "daemon_fixture.hpp"
#include "tachy/core/calibration_procedure.hpp"
#include "tachy/core/instrument_model_document.hpp"
#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/spherical.hpp"
#include "tachy/sim_hal/instrument_api.hpp"
#include "tachy/sim_hal/instrument_profile.hpp"
#include "tachy/sim_hal/scene.hpp"
#include "temp_dir.hpp"

using namespace tachy;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;
using testing::wait_for_job_end;

namespace {

namespace fs = std::filesystem;

/// A state directory that outlives one daemon and is removed at the end.
class StateDir : public testing::TempDir {
 public:
  StateDir() : TempDir("tachy-model") {}
  fs::path model_file() const { return path() / "instrument_model.json"; }
};

app::DaemonOptions options_in(const StateDir& dir, const std::string& profile = "ideal",
                              const std::string& scene = "lab") {
  app::DaemonOptions options;
  options.journal_dir = dir.path().string();
  options.profile = profile;
  options.scene = scene;
  return options;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

Eigen::Vector3d xyz(const nlohmann::json& p) {
  return {p["x"].get<double>(), p["y"].get<double>(), p["z"].get<double>()};
}

nlohmann::json exemplary_params() {
  return {{"kind", "dh"}, {"dh", core::dh_chain_json(geometry::exemplary_device_dh_model())}};
}

void write_file(const fs::path& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }

}  // namespace

TEST_CASE("the default model is the identity and points are eqn. 4.4") {
  StateDir dir;
  DaemonFixture daemon(options_in(dir));
  auto client = daemon.connect();
  const auto model = expect_ok(client->call("instrument.model"));
  CHECK(model["id"] == "identity");
  CHECK(model["kind"] == "identity");
  CHECK(model["origin"]["source"] == "default");
  expect_ok(client->call("control.acquire"));
  const auto m = expect_ok(client->call("instrument.measure"));
  CHECK(m["model_id"] == "identity");
  const Eigen::Vector3d expected =
      geometry::xyz_from_polar({m["hz"].get<double>(), m["v"].get<double>(), m["d"].get<double>()});
  CHECK((xyz(m["point"]) - expected).norm() == 0.0);
  CHECK_FALSE(fs::exists(dir.model_file()));
}

TEST_CASE("instrument.model.set installs a chain that corrects measure, journal and move, and survives a restart") {
  StateDir dir;
  const auto chain = geometry::exemplary_device_dh_model();
  const core::InstrumentModel local(chain);
  std::string id;
  {
    DaemonFixture daemon(options_in(dir));
    auto client = daemon.connect();
    expect_ok(client->call("control.acquire"));
    const auto installed = expect_ok(client->call("instrument.model.set", exemplary_params()));
    id = installed["id"].get<std::string>();
    CHECK(id == core::chain_id(chain));
    CHECK(installed["origin"]["source"] == "instrument.model.set");
    CHECK(installed["file"] == dir.model_file().string());
    CHECK(fs::exists(dir.model_file()));

    // instrument.move aims the corrected line of sight along the direction asked.
    const double hz = 0.8, v = 1.3;
    const auto moved = expect_ok(client->call("instrument.move", {{"hz", hz}, {"v", v}}));
    CHECK(moved["model_id"] == id);
    CHECK(moved["line_of_sight"]["hz"].get<double>() == doctest::Approx(hz).epsilon(1e-11));
    CHECK(moved["line_of_sight"]["v"].get<double>() == doctest::Approx(v).epsilon(1e-11));
    // The encoders were commanded away from (hz, v) by the model's departure.
    CHECK(std::abs(moved["hz"].get<double>() - hz) + std::abs(moved["v"].get<double>() - v) > 1e-6);

    // instrument.measure reports the chain's point of the raw readings.
    const auto m = expect_ok(client->call("instrument.measure"));
    CHECK(m["model_id"] == id);
    const geometry::Polar raw{m["hz"].get<double>(), m["v"].get<double>(), m["d"].get<double>()};
    CHECK((xyz(m["point"]) - local.point(raw)).norm() < 1e-12);
    CHECK((xyz(m["point"]) - geometry::xyz_from_polar(raw)).norm() > 1e-6);

    // The journal keeps the raw readings beside the corrected point and the model id.
    const auto listed = expect_ok(client->call("journal.list"));
    const auto& record = listed["records"].back();
    CHECK(record["model_id"] == id);
    CHECK(record["hz_rad"] == m["hz"]);
    CHECK(record["distance_m"] == m["d"]);
    CHECK(record["xyz_instrument"] == m["point"]);
    // A chain installed without a covariance adds no model term.
    CHECK(m["model_sigma_m"] == 0.0);

    // So does the CSV export: the raw readings, the model id and the
    // instrument-frame point in the columns after the original twelve.
    const auto csv = expect_ok(client->call("journal.export", {{"format", "csv"}}))["data"].get<std::string>();
    const auto header_end = csv.find("\r\n");
    CHECK(csv.substr(0, header_end).find(",quality_flags,model_id,x_instrument,y_instrument,z_instrument,") !=
          std::string::npos);
    const auto last_row_start = csv.rfind("\r\n", csv.size() - 3) + 2;
    const std::string last_row = csv.substr(last_row_start);
    CHECK(last_row.rfind(std::to_string(record["id"].get<std::uint64_t>()) + ",", 0) == 0);
    CHECK(last_row.find("," + id + ",") != std::string::npos);
    CHECK(last_row.find(fmt::format(",{:.4f},{:.4f},{:.4f},", record["xyz_instrument"]["x"].get<double>(),
                                    record["xyz_instrument"]["y"].get<double>(),
                                    record["xyz_instrument"]["z"].get<double>())) != std::string::npos);
  }
  DaemonFixture restarted(options_in(dir));
  auto client = restarted.connect();
  const auto model = expect_ok(client->call("instrument.model"));
  CHECK(model["id"] == id);
  CHECK(model["kind"] == "dh");
  CHECK(model["origin"]["source"] == "instrument.model.set");
  expect_ok(client->call("control.acquire"));
  CHECK(expect_ok(client->call("instrument.measure"))["model_id"] == id);
  // Back to the identity, also persisted.
  CHECK(expect_ok(client->call("instrument.model.set", {{"kind", "identity"}}))["id"] == "identity");
  CHECK(expect_ok(client->call("instrument.measure"))["model_id"] == "identity");
}

TEST_CASE("a model refused by instrument.model.set changes nothing") {
  StateDir dir;
  DaemonFixture daemon(options_in(dir));
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto installed = expect_ok(client->call("instrument.model.set", exemplary_params()));
  const std::string before = read_text(dir.model_file());
  auto bad = exemplary_params();
  bad["dh"]["links"][1]["a_m"] = nullptr;
  const auto refused = client->call("instrument.model.set", bad);
  CHECK(error_code_of(refused) == "invalid_params");
  REQUIRE(std::holds_alternative<protocol_client::CallError>(refused));
  CHECK(std::get<protocol_client::CallError>(refused).message.find("dh.links[1].a_m") != std::string::npos);
  auto improper = exemplary_params();
  improper["dh"]["base"]["rotation"][0][0] = 3.0;
  CHECK(error_code_of(client->call("instrument.model.set", improper)) == "invalid_params");
  CHECK(error_code_of(client->call("instrument.model.set", {{"kind", "dh"}})) == "invalid_params");
  CHECK(error_code_of(client->call("instrument.model.set", {{"kind", "spherical"}})) == "invalid_params");
  CHECK(error_code_of(client->call("instrument.model.set", {{"kind", "identity"}, {"extra", 1}})) == "invalid_params");
  CHECK(expect_ok(client->call("instrument.model"))["id"] == installed["id"]);
  CHECK(read_text(dir.model_file()) == before);
}

TEST_CASE("a corrupt model file stops the daemon's start with a clear error and is left as it was") {
  StateDir dir;
  {
    DaemonFixture daemon(options_in(dir));
    auto client = daemon.connect();
    expect_ok(client->call("control.acquire"));
    expect_ok(client->call("instrument.model.set", exemplary_params()));
  }
  const std::string good = read_text(dir.model_file());
  auto refused_start = [&](const std::string& text) {
    write_file(dir.model_file(), text);
    std::string error;
    try {
      DaemonFixture started(options_in(dir));
    } catch (const std::runtime_error& e) {
      error = e.what();
    }
    CHECK(error.find(fmt::format("instrument model {} is refused", dir.model_file().string())) != std::string::npos);
    CHECK(read_text(dir.model_file()) == text);
  };
  refused_start(good.substr(0, good.size() / 2));  // truncated
  auto document = nlohmann::json::parse(good);
  document["version"] = 9;
  refused_start(document.dump());
  document["version"] = 1;
  document["dh"]["edm_tool"]["t_m"][0] = 0.5;  // an edit that does not match the id
  refused_start(document.dump());
  // Restored, it starts again with the model.
  write_file(dir.model_file(), good);
  DaemonFixture daemon(options_in(dir));
  CHECK(expect_ok(daemon.connect()->call("instrument.model"))["kind"] == "dh");
}

namespace {

/// The largest distance between the points tachyd reported and the truth
/// over directions that return a distance in [min_d, max_d].
struct Worst {
  double error_m = 0.0;
  int shots = 0;
};

Worst measure_against_truth(protocol_client::Client& client, const sim_hal::InstrumentApi& api, double min_d,
                            double max_d) {
  Worst worst;
  for (int i = 0; i < 8; ++i) {
    for (double v : {0.05, 0.5, 1.0, 1.4, 1.5708, 1.7, 2.2}) {
      expect_ok(client.call("instrument.move", {{"hz", 0.01 + 0.785398 * i}, {"v", v}}));
      const auto shot = client.call("instrument.measure");
      if (!std::holds_alternative<nlohmann::json>(shot)) continue;
      const auto& m = std::get<nlohmann::json>(shot);
      const double d = m["d"].get<double>();
      if (d < min_d || d > max_d) continue;
      const auto truth = expect_ok(client.call("sim.truth"));
      const geometry::JointAngles q{truth["pointing"]["hz"].get<double>(), truth["pointing"]["v"].get<double>()};
      worst.error_m = std::max(worst.error_m, (xyz(m["point"]) - api.ip_dist(q, d)).norm());
      ++worst.shots;
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("calibrate.dh install: true corrects points on the noise-free exemplary device to the stated bounds") {
  StateDir dir;
  const nlohmann::json noise_free = {{"base", "exemplary-dh"},
                                     {"name", "exemplary-noise-free"},
                                     {"angles", {{"sensor_sigma_rad", 0.0}, {"actuator_sigma_rad", 0.0}}},
                                     {"edm", {{"u1_m", 0.0}, {"u2_ppm", 0.0}}}};
  const fs::path profile = dir.path() / "profile.json";
  write_file(profile, noise_free.dump());
  // Walls 100 m from the station, floor and ceiling 8 m below and above it.
  const fs::path far_box = dir.path() / "far_box.obj";
  write_file(far_box,
             "v -100 -100 -8\nv 100 -100 -8\nv 100 100 -8\nv -100 100 -8\n"
             "v -100 -100 8\nv 100 -100 8\nv 100 100 8\nv -100 100 8\n"
             "f 1 3 2\nf 1 4 3\nf 5 6 7\nf 5 7 8\nf 1 2 6\nf 1 6 5\n"
             "f 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  const sim_hal::InstrumentApi api(sim_hal::load_profile_file(profile));
  std::uint64_t job_id = 0;
  {
    DaemonFixture daemon(options_in(dir, profile.string()));
    auto client = daemon.connect();
    expect_ok(client->call("control.acquire"));
    const Worst identity = measure_against_truth(*client, api, 0.0, 10.0);
    const auto started = expect_ok(client->call("calibrate.dh", {{"samples_per_joint", 15},
                                                                 {"cross_validation_hz_steps", 24},
                                                                 {"cross_validation_v_steps", 9},
                                                                 {"install", true}}));
    job_id = started["job_id"].get<std::uint64_t>();
    REQUIRE(wait_for_job_end(*client, job_id)["state"] == "done");
    const auto result = expect_ok(client->call("job.result", {{"job_id", job_id}}));
    const auto model = expect_ok(client->call("instrument.model"));
    CHECK(result["installed_model"]["id"] == model["id"]);
    CHECK(model["origin"]["source"] == "calibrate.dh");
    CHECK(model["origin"]["job_id"] == job_id);
    CHECK(model["origin"]["residuals"] == result["errors"]);
    // The refinement's covariance is installed with the chain, over the 20
    // identifiable parameters.
    REQUIRE(result["refinement"]["covariance"].is_object());
    CHECK(model["covariance"] == result["refinement"]["covariance"]);
    CHECK(model["covariance"]["parameters"].size() == 20);
    CHECK(model["version"] == 2);
    // A shot corrected by it states the model's own (noise-free: tiny) covariance.
    const auto shot = expect_ok(client->call("instrument.measure"));
    CHECK(shot["model_sigma_m"].get<double>() > 0.0);
    CHECK(shot["model_sigma_m"].get<double>() < 1e-9);
    const Worst corrected = measure_against_truth(*client, api, 0.0, 10.0);
    MESSAGE("lab scene: identity ", identity.error_m, " m, installed ", corrected.error_m, " m over ", corrected.shots,
            " shots");
    CHECK(corrected.shots > 30);
    CHECK(identity.error_m > 1e-4);
    CHECK(corrected.error_m < 10e-6);
  }
  // The model comes back from its file in a daemon standing in the far box.
  DaemonFixture far(options_in(dir, profile.string(), far_box.string()));
  auto client = far.connect();
  expect_ok(client->call("control.acquire"));
  CHECK(expect_ok(client->call("instrument.model"))["origin"]["job_id"] == job_id);
  const Worst near = measure_against_truth(*client, api, 0.0, 10.0 + 1e-6);
  const Worst at_100 = measure_against_truth(*client, api, 99.0, 102.0);
  MESSAGE("far box: ", near.shots, " shots at 10 m: ", near.error_m, " m; ", at_100.shots,
          " at 100 m: ", at_100.error_m, " m");
  CHECK(near.shots > 0);
  CHECK(near.error_m < 10e-6);
  CHECK(at_100.shots > 0);
  CHECK(at_100.error_m < 50e-6);
  // instrument.model.set takes the covariance back with the chain, and
  // refuses a damaged one, the installed model staying as it was.
  const auto model = expect_ok(client->call("instrument.model"));
  REQUIRE(model["covariance"].is_object());
  auto params = nlohmann::json{{"kind", "dh"}, {"dh", model["dh"]}, {"covariance", model["covariance"]}};
  CHECK(expect_ok(client->call("instrument.model.set", params))["covariance"] == model["covariance"]);
  params["covariance"]["matrix"][0][0] = -1.0;
  CHECK(error_code_of(client->call("instrument.model.set", params)) == "invalid_params");
  CHECK(expect_ok(client->call("instrument.model"))["covariance"] == model["covariance"]);
}

TEST_CASE("a calibrate.dh that fails its verdict or is refused leaves the previous model in force and on disk") {
  StateDir dir;
  // The exemplary device with its EDM 2 cm off the axis: beyond the ±1 cm
  // bound of eqn. 4.10, so the extraction cannot end in a good model.
  nlohmann::json kinematics = core::instrument_model_json(geometry::exemplary_device_dh_model());
  kinematics["edm_tool"]["t_m"][0] = kinematics["edm_tool"]["t_m"][0].get<double>() + 0.02;
  const nlohmann::json off_axis = {{"base", "exemplary-dh"}, {"name", "edm-off-axis"}, {"kinematics", kinematics}};
  const fs::path profile = dir.path() / "profile.json";
  write_file(profile, off_axis.dump());
  DaemonFixture daemon(options_in(dir, profile.string()));
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto installed = expect_ok(client->call("instrument.model.set", exemplary_params()));
  const std::string before = read_text(dir.model_file());
  const auto measured_before = expect_ok(client->call("instrument.measure"));

  const auto started = expect_ok(client->call("calibrate.dh", {{"samples_per_joint", 8}, {"install", true}}));
  const auto job_id = started["job_id"].get<std::uint64_t>();
  const auto status = wait_for_job_end(*client, job_id);
  CHECK(status["state"] == "failed");
  const std::string code = status["error"]["code"].get<std::string>();
  MESSAGE("calibrate.dh on the off-axis EDM: ", code, ": ", status["error"]["message"].get<std::string>());
  CHECK((code == "calibration_failed" || code == "calibration_unreliable"));
  const auto model = expect_ok(client->call("instrument.model"));
  CHECK(model["id"] == installed["id"]);
  CHECK(model["origin"]["source"] == "instrument.model.set");
  CHECK(read_text(dir.model_file()) == before);
  const auto measured_after = expect_ok(client->call("instrument.measure"));
  CHECK(measured_after["model_id"] == installed["id"]);

  // Refused before it starts (too few samples per joint): nothing changes either.
  CHECK(error_code_of(client->call("calibrate.dh", {{"samples_per_joint", 2}, {"install", true}})) == "invalid_params");
  CHECK(expect_ok(client->call("instrument.model"))["id"] == installed["id"]);
  CHECK(read_text(dir.model_file()) == before);
  CHECK(measured_before["model_id"] == installed["id"]);
}

TEST_CASE("corner.measure goes through the installed model and still finds the lab board corner") {
  StateDir dir;
  DaemonFixture daemon(options_in(dir, "exemplary-dh"));
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  // The simulator's own chain, installed as a client could install any chain.
  const auto installed = expect_ok(client->call("instrument.model.set", exemplary_params()));
  const auto truth = expect_ok(client->call("sim.truth"));
  sim_hal::StationPose station;
  const auto& s = truth["station"];
  station.position_world = xyz(s["position"]);
  station.heading_rad = s["heading_rad"].get<double>();
  Eigen::Vector3d corner = Eigen::Vector3d::Zero();
  for (const auto& c : truth["corners"]) {
    if (c["name"] == "board_top_right") corner = sim_hal::world_from_instrument(station).inverse() * xyz(c["point"]);
  }
  REQUIRE(corner.norm() > 1.0);
  const auto polar = geometry::polar_from_xyz(corner);
  const auto started = expect_ok(client->call("corner.measure", {{"method", "support_plane"},
                                                                 {"target", {{"hz", polar.hz_rad}, {"v", polar.v_rad}}},
                                                                 {"face", "lower_left"},
                                                                 {"roi_radius_m", 0.2}}));
  const auto job_id = started["job_id"].get<std::uint64_t>();
  REQUIRE(wait_for_job_end(*client, job_id)["state"] == "done");
  const auto r = expect_ok(client->call("job.result", {{"job_id", job_id}}));
  int corrected = 0;
  for (const auto& m : r["measurements"]) {
    const auto& shot = m["measurement"];
    if (!shot.is_object() || !shot.contains("model_id")) continue;
    CHECK(shot["model_id"] == installed["id"]);
    ++corrected;
  }
  CHECK(corrected >= 3);
  CHECK(r["integrity"]["verdict"] == "good");
  const double error = (xyz(r["point"]) - corner).norm();
  MESSAGE("corner error with the model installed ", error, " m, sigma ", r["sigma_m"].get<double>(), " m");
  CHECK(error < 3.0 * r["sigma_m"].get<double>());
}
