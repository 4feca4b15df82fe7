// SPDX-License-Identifier: Apache-2.0
// corner.measure end to end on the `lab` scene: the board's top right corner
// (thesis fig. 5.12 b) with every method, by direction and by pixel, against
// the simulator's ground truth.
#include <doctest/doctest.h>

#include <cmath>

#include "daemon_fixture.hpp"
#include "tachy/geometry/camera_model.hpp"
#include "tachy/geometry/spherical.hpp"
#include "tachy/sim_hal/instrument_profile.hpp"
#include "tachy/sim_hal/scene.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;
using testing::wait_for_job_end;

namespace {

/// The named corner of sim.truth in the instrument frame.
Eigen::Vector3d truth_in_instrument(protocol_client::Client& client, const std::string& name) {
  const auto truth = expect_ok(client.call("sim.truth"));
  const auto& s = truth["station"];
  sim_hal::StationPose station;
  station.position_world = {s["position"]["x"].get<double>(), s["position"]["y"].get<double>(),
                            s["position"]["z"].get<double>()};
  station.heading_rad = s["heading_rad"].get<double>();
  station.tilt_x_rad = s.value("tilt_x_rad", 0.0);
  station.tilt_y_rad = s.value("tilt_y_rad", 0.0);
  for (const auto& c : truth["corners"]) {
    if (c["name"] == name) {
      const Eigen::Vector3d p_world(c["point"]["x"].get<double>(), c["point"]["y"].get<double>(),
                                    c["point"]["z"].get<double>());
      return sim_hal::world_from_instrument(station).inverse() * p_world;
    }
  }
  FAIL("no corner " << name);
  return {};
}

nlohmann::json measure(protocol_client::Client& client, const nlohmann::json& params) {
  const auto started = expect_ok(client.call("corner.measure", params));
  const auto job_id = started["job_id"].get<std::uint64_t>();
  const auto end = wait_for_job_end(client, job_id);
  const auto result = expect_ok(client.call("job.result", {{"job_id", job_id}}));
  if (end["state"] != "done") FAIL_CHECK("job ended " << end.dump() << " result " << result.dump());
  return result;
}

Eigen::Vector3d point_of(const nlohmann::json& r) {
  return {r["point"]["x"].get<double>(), r["point"]["y"].get<double>(), r["point"]["z"].get<double>()};
}

}  // namespace

TEST_CASE("corner.measure finds the lab board corner with every method by direction") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const Eigen::Vector3d truth = truth_in_instrument(*client, "board_top_right");
  const auto polar = geometry::polar_from_xyz(truth);
  // direct: refused there (the next test); every other method reports a good corner.
  for (const std::string method : {"nearby", "support_point", "support_line", "support_plane", "robust_line", "robust_plane"}) {
    CAPTURE(method);
    const auto r = measure(*client, {{"method", method},
                                     {"target", {{"hz", polar.hz_rad}, {"v", polar.v_rad}}},
                                     {"face", "lower_left"},
                                     {"roi_radius_m", 0.2}});
    REQUIRE(r.contains("point"));
    CHECK(r["method"] == method);
    const double error = (point_of(r) - truth).norm();
    const double sigma = r["sigma_m"].get<double>();
    CHECK(sigma > 0.0);
    CHECK(r["covariance"].size() == 3);
    CHECK(r["measurements"].size() >= 1);
    MESSAGE(method << ": error " << error * 1e3 << " mm, sigma " << sigma * 1e3 << " mm");
    CHECK(r["integrity"]["verdict"] == "good");
    CHECK(r["integrity"]["checks"].size() >= 3);
    // support_line takes one check shot on its line next to the corner, not in its fit.
    std::size_t check_shots = 0;
    for (const auto& m : r["measurements"]) check_shots += m["role"] == "check";
    bool checked_at_corner = false;
    for (const auto& c : r["integrity"]["checks"])
      checked_at_corner = checked_at_corner || c["name"] == "fit_at_corner";
    CHECK(check_shots == (method == "support_line" ? 1U : 0U));
    CHECK(checked_at_corner == (method == "support_line"));
    // The stated uncertainty covers the error (3 sigma: one corner, not a coverage study).
    CHECK(error < 3.0 * sigma);
    CHECK(error < 6e-3);
  }
}

/// A corner.measure job that must fail: its job.result (state, error, error_data).
nlohmann::json measure_failure(protocol_client::Client& client, const nlohmann::json& params) {
  const auto started = expect_ok(client.call("corner.measure", params));
  const auto job_id = started["job_id"].get<std::uint64_t>();
  const auto end = wait_for_job_end(client, job_id);
  CHECK(end["state"] == "failed");
  return expect_ok(client.call("job.result", {{"job_id", job_id}}));
}

TEST_CASE("corner.measure refuses the direct shot at the lab board corner as mixed_target") {
  // The beam at the very corner misses the board and meets the wall 0.5 m
  // behind it (thesis fig. 5.1); the probes inside the face show the step.
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto polar = geometry::polar_from_xyz(truth_in_instrument(*client, "board_top_right"));
  const auto r = measure_failure(*client, {{"method", "direct"},
                                           {"target", {{"hz", polar.hz_rad}, {"v", polar.v_rad}}},
                                           {"face", "lower_left"}});
  CHECK(r["error"]["code"] == "mixed_target");
  CHECK_FALSE(r.contains("point"));
  const auto& data = r["error_data"];
  CHECK(data["failed"] == nlohmann::json::array({"depth_step_target"}));
  CHECK(data["integrity"]["verdict"] == "failed");
  CHECK(data["advice"].get<std::string>().find("support_plane") != std::string::npos);
  for (const auto& c : data["integrity"]["checks"]) {
    if (c["name"] != "depth_step_target") continue;
    CHECK(c["value"].get<double>() > 0.3);  // the wall, not the board
    CHECK(c["value"].get<double>() > c["limit"].get<double>());
  }
  // Without a face the probes have nowhere to go: invalid params.
  CHECK(error_code_of(client->call("corner.measure", {{"method", "direct"},
                                                      {"target", {{"hz", polar.hz_rad}, {"v", polar.v_rad}}}})) ==
        "invalid_params");
}

TEST_CASE("corner.measure refuses the wrong face at the lab board corner as face_mismatch") {
  // upper_right of the board's top right corner is the wall behind it: the
  // wall continues across both edges, so the corner is none of the wall's.
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto polar = geometry::polar_from_xyz(truth_in_instrument(*client, "board_top_right"));
  for (const std::string method : {"support_plane", "robust_plane", "nearby"}) {
    CAPTURE(method);
    const auto r = measure_failure(*client, {{"method", method},
                                             {"target", {{"hz", polar.hz_rad}, {"v", polar.v_rad}}},
                                             {"face", "upper_right"},
                                             {"roi_radius_m", 0.2}});
    CHECK(r["error"]["code"] == "face_mismatch");
    const auto& failed = r["error_data"]["failed"];
    REQUIRE(failed.size() >= 1);
    CHECK(failed[0].get<std::string>().starts_with("edge_"));
    CHECK(r["error_data"]["advice"].get<std::string>().find("face") != std::string::npos);
  }
}

TEST_CASE("corner.measure takes the target as a pixel of a captured image") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const Eigen::Vector3d truth = truth_in_instrument(*client, "board_top_right");
  const auto polar = geometry::polar_from_xyz(truth);
  // Point a little off the corner, then find its pixel with the camera model
  // the daemon uses (spherical kinematics of the ms60-like profile).
  const core::Direction aim{polar.hz_rad - 0.002, polar.v_rad + 0.001};
  const auto profile = sim_hal::builtin_profile("ms60-like");
  const auto& k = profile.camera.intrinsics;
  const geometry::CameraModel camera({k.fx_px, k.fy_px, k.cx_px, k.cy_px, k.width_px, k.height_px});
  const auto T_base_cam = geometry::tool_pose(profile.kinematics.model(), geometry::Tool::kCamera,
                                              geometry::JointAngles{aim.hz_rad, aim.v_rad});
  for (const std::string method : {"support_point", "support_plane", "robust_line", "robust_plane"}) {
    CAPTURE(method);
    // The servo stops within arc seconds of the aim; the pixel is computed
    // for the aim, so the target carries that pointing error (≈ 0.05 mm here).
    const auto pixel = geometry::pixel_from_angles(camera, T_base_cam, polar.hz_rad, polar.v_rad);
    REQUIRE(pixel.has_value());
    const auto r = measure(*client, {{"method", method},
                                     {"target", {{"pixel", {pixel->x(), pixel->y()}}, {"hz", aim.hz_rad}, {"v", aim.v_rad}}},
                                     {"face", "lower_left"},
                                     {"roi_radius_m", 0.2}});
    REQUIRE(r.contains("point"));
    CHECK(r["target"]["pixel"].size() == 2);
    const double error = (point_of(r) - truth).norm();
    MESSAGE(method << " by pixel: error " << error * 1e3 << " mm, sigma " << r["sigma_m"].get<double>() * 1e3 << " mm");
    CHECK(error < 6e-3);
  }
}

TEST_CASE("corner.measure rejects bad params before starting a job") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  CHECK(error_code_of(client->call("corner.measure", {{"method", "guess"}, {"target", {{"hz", 0.0}, {"v", 1.5}}}})) ==
        "invalid_params");
  // Automatic support needs the face.
  CHECK(error_code_of(client->call("corner.measure",
                                   {{"method", "support_plane"}, {"target", {{"hz", 0.0}, {"v", 1.5}}}})) ==
        "invalid_params");
  CHECK(error_code_of(client->call("corner.measure", {{"method", "nearby"},
                                                      {"target", {{"hz", 0.0}, {"v", 1.5}}},
                                                      {"face", "lower_left"},
                                                      {"robust", true}})) == "invalid_params");
}
