// SPDX-License-Identifier: Apache-2.0
// tachyctl's commands, run in-process (tachyctl::run) against an in-process
// daemon: exit codes 0/1/2, --json printing exactly the result, --unit.
#include <doctest/doctest.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_fixture.hpp"
#include "tachy/mesh_io/obj_writer.hpp"
#include "tachy/sim_hal/scene_library.hpp"
#include "tachyctl/cli.hpp"

using namespace tachy;
using namespace std::chrono_literals;
using testing::DaemonFixture;
using testing::expect_ok;

namespace {

struct Run {
  int code = -1;
  std::string out;
  std::string err;
};

Run tachyctl_run(const DaemonFixture& daemon, std::vector<std::string> args) {
  args.insert(args.begin(), {"--connect", "127.0.0.1:" + std::to_string(daemon.port())});
  std::ostringstream out;
  std::ostringstream err;
  Run r;
  r.code = tachyctl::run(args, out, err, false);
  r.out = out.str();
  r.err = err.str();
  return r;
}

nlohmann::json json_of(const Run& r) {
  // --json: exactly one JSON text and a newline.
  REQUIRE(!r.out.empty());
  CHECK(r.out.back() == '\n');
  CHECK(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  return nlohmann::json::parse(r.out);
}

constexpr double kPi = 3.141592653589793;

/// The number after "hz: " in people's output.
double shown_hz(const Run& r) {
  const auto at = r.out.find("hz: ");
  REQUIRE(at != std::string::npos);
  return std::stod(r.out.substr(at + 4));
}

}  // namespace

TEST_CASE("tachyctl ping info status with and without json") {
  DaemonFixture daemon;
  const auto ping = tachyctl_run(daemon, {"ping"});
  CHECK(ping.code == 0);
  CHECK(ping.out == "pong: true\n");
  CHECK(ping.err.empty());
  const auto json_ping = tachyctl_run(daemon, {"--json", "ping"});
  CHECK(json_ping.code == 0);
  CHECK(json_ping.out == "{\"pong\":true}\n");
  const auto info = tachyctl_run(daemon, {"--json", "info"});
  CHECK(info.code == 0);
  CHECK(json_of(info)["simulated"] == true);
  const auto status = tachyctl_run(daemon, {"status"});
  CHECK(status.code == 0);
  CHECK(status.out.find("state: idle") != std::string::npos);
}

TEST_CASE("tachyctl move angles and measure in deg gon and rad") {
  DaemonFixture daemon;
  // 100 gon, 90 gon = π/2, 0.45 π on the wire.
  const auto moved = tachyctl_run(daemon, {"--unit", "gon", "--json", "move", "100", "90"});
  REQUIRE(moved.code == 0);
  const auto reached = json_of(moved);
  CHECK(reached["hz"].get<double>() == doctest::Approx(kPi / 2).epsilon(1e-4));
  CHECK(reached["v"].get<double>() == doctest::Approx(0.45 * kPi).epsilon(1e-4));
  const auto gon = tachyctl_run(daemon, {"--unit", "gon", "angles"});
  CHECK(gon.code == 0);
  CHECK(shown_hz(gon) == doctest::Approx(100.0).epsilon(1e-4));
  CHECK(gon.out.find(" gon\n") != std::string::npos);
  const auto deg = tachyctl_run(daemon, {"angles"});
  CHECK(shown_hz(deg) == doctest::Approx(90.0).epsilon(1e-4));
  CHECK(deg.out.find("°") != std::string::npos);
  const auto rad = tachyctl_run(daemon, {"--unit", "RAD", "angles"});
  CHECK(shown_hz(rad) == doctest::Approx(kPi / 2).epsilon(1e-4));
  CHECK(rad.out.find(" rad\n") != std::string::npos);
  // A negative angle is a value, not an option (wrapped to [0, 360°)).
  const auto negative = tachyctl_run(daemon, {"--json", "move", "-10", "85"});
  REQUIRE(negative.code == 0);
  CHECK(json_of(negative)["hz"].get<double>() == doctest::Approx(2 * kPi - 10 * kPi / 180).epsilon(1e-4));
  const auto shot = tachyctl_run(daemon, {"--json", "measure", "--mode", "fast"});
  REQUIRE(shot.code == 0);
  const auto m = json_of(shot);
  CHECK(m["mode"] == "fast");
  CHECK(m["d"].get<double>() > 0.0);
  const auto human = tachyctl_run(daemon, {"measure"});
  CHECK(human.code == 0);
  CHECK(human.out.find("d:  ") != std::string::npos);
  CHECK(human.out.find("point (instrument frame)") != std::string::npos);
}

TEST_CASE("tachyctl laser stop and watch") {
  DaemonFixture daemon;
  CHECK(tachyctl_run(daemon, {"laser", "on"}).out == "on: true\n");
  CHECK(tachyctl_run(daemon, {"--json", "laser", "off"}).out == "{\"on\":false}\n");
  const auto stop = tachyctl_run(daemon, {"--json", "stop"});
  CHECK(stop.code == 0);
  CHECK(json_of(stop)["state"] == "idle");
  // watch ends after --count events; another client makes some.
  Run watched;
  std::atomic<bool> watching = true;
  std::thread watcher([&] {
    watched = tachyctl_run(daemon, {"--json", "watch", "--count", "2", "measurements"});
    watching = false;
  });
  auto actor = daemon.connect();
  expect_ok(actor->call("control.acquire"));
  // Shots until the watcher has seen two (it may subscribe after the first few).
  int shots = 0;
  for (; watching && shots < 5000; ++shots) {
    expect_ok(actor->call("instrument.measure"));
    std::this_thread::sleep_for(5ms);
  }
  REQUIRE(shots < 5000);
  watcher.join();
  CHECK(watched.code == 0);
  std::istringstream lines(watched.out);
  std::string line;
  int events = 0;
  while (std::getline(lines, line)) {
    const auto event = nlohmann::json::parse(line);
    CHECK(event["method"] == "event.measurements");
    ++events;
  }
  CHECK(events == 2);
}

TEST_CASE("tachyctl scans wait for the job and print its points") {
  DaemonFixture daemon;
  const auto circle = tachyctl_run(daemon, {"scan", "circle", "--radius", "1", "--points", "4"});
  CHECK(circle.code == 0);
  CHECK(circle.out.find("job 1 done: 4 points") != std::string::npos);
  const auto points = tachyctl_run(daemon, {"--json", "scan", "points", "--targets", "[[30,90],[35,95]]", "--tsp"});
  CHECK(points.code == 0);
  const auto result = json_of(points);
  CHECK(result["points"].size() == 2);
  CHECK(result["order"] == "tsp");
  const auto queued = tachyctl_run(daemon, {"--json", "scan", "--no-wait", "grid", "--hz-min", "30", "--hz-max", "31",
                                            "--v-min", "89", "--v-max", "90", "--step", "0.5"});
  CHECK(queued.code == 0);
  const auto job_id = json_of(queued)["job_id"].get<std::uint64_t>();
  CHECK(job_id == 3);
  std::string state;
  for (int i = 0; i < 500 && state != "done"; ++i) {
    const auto status = tachyctl_run(daemon, {"--json", "job", "status", std::to_string(job_id)});
    REQUIRE(status.code == 0);
    state = json_of(status)["state"].get<std::string>();
    if (state != "done") std::this_thread::sleep_for(5ms);
  }
  CHECK(state == "done");
  const auto list = tachyctl_run(daemon, {"job", "list"});
  CHECK(list.code == 0);
  CHECK(list.out.find("job 3 scan.grid done: 9/9") != std::string::npos);
  const auto job_result = tachyctl_run(daemon, {"--json", "job", "result", "3"});
  CHECK(json_of(job_result)["points"].size() == 9);
  // More points than one job.result page (1000): tachyctl joins the pages.
  const auto large = tachyctl_run(daemon, {"--json", "scan", "circle", "--radius", "5", "--points", "1500"});
  REQUIRE(large.code == 0);
  const auto large_result = json_of(large);
  CHECK(large_result["points"].size() == 1500);
  CHECK(large_result["points"].back()["index"] == 1499);
  CHECK_FALSE(large_result.contains("next_offset"));
  // A bad target list is a usage error; a range the daemon refuses, an RPC error.
  CHECK(tachyctl_run(daemon, {"scan", "points", "--targets", "[[30]]"}).code == 2);
  const auto refused = tachyctl_run(daemon, {"scan", "points", "--targets", "[[30,200]]"});
  CHECK(refused.code == 1);
  CHECK(refused.err.find("[invalid_params]") != std::string::npos);
}

TEST_CASE("tachyctl journal export pages through a journal larger than one page") {
  DaemonFixture daemon;
  nlohmann::json targets = nlohmann::json::array();
  for (int i = 0; i < 120; ++i) targets.push_back(nlohmann::json::array({30.0 + 0.01 * i, 90.0}));
  REQUIRE(tachyctl_run(daemon, {"scan", "points", "--targets", targets.dump()}).code == 0);
  // Small output queues make small export pages (an eighth of the queue).
  daemon.on_daemon([](app::Daemon& d) {
    app::SessionLimits limits;
    limits.max_queued_bytes = 32 * 1024;
    d.server().set_limits(limits);
    return 0;
  });
  const auto pages = tachyctl_run(daemon, {"--json", "journal", "export", "--format", "csv"});
  REQUIRE(pages.code == 0);
  // --json: one result per page.
  CHECK(std::count(pages.out.begin(), pages.out.end(), '\n') > 1);
  const auto csv = tachyctl_run(daemon, {"journal", "export", "--format", "csv"});
  REQUIRE(csv.code == 0);
  CHECK(csv.out.rfind("id,x_e,y_n,z_h", 0) == 0);
  CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') == 121);  // one header, 120 rows
  CHECK(csv.out.find("id,x_e", 1) == std::string::npos);
  const auto json = tachyctl_run(daemon, {"journal", "export", "--format", "json"});
  REQUIRE(json.code == 0);
  const auto records = nlohmann::json::parse(json.out);
  REQUIRE(records.size() == 120);
  CHECK(records.back()["id"] == 120);
  const auto from = tachyctl_run(daemon, {"journal", "export", "--format", "json", "--from-id", "101"});
  CHECK(nlohmann::json::parse(from.out).size() == 20);
  const auto list = tachyctl_run(daemon, {"--json", "journal", "list", "--offset", "100", "--limit", "5"});
  CHECK(json_of(list)["records"].size() == 5);
}

TEST_CASE("tachyctl exit codes 1 for daemon errors and 2 for usage and connection errors") {
  DaemonFixture daemon;
  const auto not_controller = tachyctl_run(daemon, {"call", "instrument.move", R"({"hz":1,"v":1.5})"});
  CHECK(not_controller.code == 1);
  CHECK(not_controller.err.find("[not_controller]") != std::string::npos);
  CHECK(not_controller.out.empty());
  const auto raw = tachyctl_run(daemon, {"--json", "call", "system.version"});
  CHECK(raw.code == 0);
  CHECK(json_of(raw)["protocol"] == 1);
  CHECK(tachyctl_run(daemon, {"call", "no.such"}).code == 1);
  CHECK(tachyctl_run(daemon, {"call", "system.ping", "[1]"}).code == 2);
  CHECK(tachyctl_run(daemon, {"job", "status", "77"}).code == 1);
  CHECK(tachyctl_run(daemon, {"--unit", "furlong", "angles"}).code == 2);
  CHECK(tachyctl_run(daemon, {"laser", "maybe"}).code == 2);
  CHECK(tachyctl_run(daemon, {"measure", "--mode", "slow"}).code == 2);
  CHECK(tachyctl_run(daemon, {}).code == 2);
  CHECK(tachyctl_run(daemon, {"frobnicate"}).code == 2);
  // --help is not an error.
  CHECK(tachyctl_run(daemon, {"--help"}).code == 0);
  std::ostringstream out;
  std::ostringstream err;
  CHECK(tachyctl::run({"--connect", "127.0.0.1:1", "ping"}, out, err, false) == 2);
  CHECK(err.str().find("cannot connect") != std::string::npos);
  CHECK(tachyctl::run({"--connect", "no-port", "ping"}, out, err, false) == 2);
}

TEST_CASE("tachyctl corner measures the lab board corner and prints it") {
  DaemonFixture daemon;
  // The board's top-right corner of the lab scene: instrument frame (0.3, 4.8, 0.225) m.
  const auto measured = tachyctl_run(
      daemon, {"--json", "--unit", "rad", "corner", "support_line", "0.062419", "1.524047", "--face", "lower_left"});
  REQUIRE(measured.code == 0);
  const auto result = json_of(measured);
  CHECK(result["method"] == "support_line");
  CHECK(result["point"]["x"].get<double>() == doctest::Approx(0.3).epsilon(0.01));
  CHECK(result["point"]["y"].get<double>() == doctest::Approx(4.8).epsilon(0.001));
  CHECK(result["point"]["z"].get<double>() == doctest::Approx(0.225).epsilon(0.02));
  CHECK(result["sigma_m"].get<double>() > 0.0);

  const auto human = tachyctl_run(daemon, {"--unit", "rad", "corner", "nearby", "0.062419", "1.524047", "--face",
                                           "lower_left"});
  CHECK(human.code == 0);
  CHECK(human.out.find("corner (nearby): x 0.") != std::string::npos);
  CHECK(human.out.find("sigma") != std::string::npos);
  CHECK(human.out.find("integrity: good") != std::string::npos);

  // A missing zenith angle is a usage error; an unknown method the daemon's invalid params.
  CHECK(tachyctl_run(daemon, {"corner", "nearby", "3.5"}).code == 2);
  const auto unknown = tachyctl_run(daemon, {"--unit", "rad", "corner", "best", "0.062419", "1.524047"});
  CHECK(unknown.code == 1);
}

TEST_CASE("tachyctl corner prints the code and the advice of a refused corner and exits 1") {
  DaemonFixture daemon;
  // The issue's two lab cases (docs/scenes.md): the direct shot at the board's
  // top right corner meets the wall behind it; upper_right is the wall.
  const auto direct = tachyctl_run(daemon, {"corner", "direct", "3.57634", "87.32152", "--face", "lower_left"});
  CHECK(direct.code == 1);
  CHECK(direct.out.find("error mixed_target") != std::string::npos);
  CHECK(direct.out.find("check failed: depth_step_target") != std::string::npos);
  CHECK(direct.out.find("advice: ") != std::string::npos);
  CHECK(direct.out.find("corner (direct)") == std::string::npos);  // no point
  const auto wrong = tachyctl_run(daemon, {"corner", "support_plane", "3.57634", "87.32152", "--face", "upper_right"});
  CHECK(wrong.code == 1);
  CHECK(wrong.out.find("error face_mismatch") != std::string::npos);
  CHECK(wrong.out.find("check failed: edge_") != std::string::npos);
  CHECK(wrong.out.find("advice: ") != std::string::npos);
  CHECK(wrong.out.find("corner (support_plane)") == std::string::npos);
}

TEST_CASE("tachyctl cad upload, register corner and refine, station get, set and clear") {
  DaemonFixture daemon;
  auto scene = sim_hal::make_builtin_scene("lab");
  REQUIRE(std::holds_alternative<sim_hal::Scene>(scene));
  std::filesystem::create_directories(daemon.journal_dir());
  const auto obj = daemon.journal_dir() / "lab_cad.obj";
  std::ofstream(obj) << mesh_io::write_obj(*std::get<sim_hal::Scene>(scene).cad_mesh);

  const auto no_model = tachyctl_run(daemon, {"cad", "corners"});
  CHECK(no_model.code == 1);
  CHECK(no_model.err.find("no CAD model is loaded") != std::string::npos);

  // The OBJ is about 4 KiB, one chunk; the chunking itself is covered by registration_test.
  const auto uploaded = tachyctl_run(daemon, {"cad", "upload", obj.string()});
  REQUIRE(uploaded.code == 0);
  CHECK(uploaded.out.find("140 triangles") != std::string::npos);
  const auto info = json_of(tachyctl_run(daemon, {"--json", "cad", "info", "--polygons", "2"}));
  CHECK(info["polygons"].size() == 2);

  CHECK(tachyctl_run(daemon, {"station", "get"}).out.find("not registered") != std::string::npos);
  // The north-east ceiling corner (6, 5, 3) from the default station (0.5, 2.2, 1.5), heading 90°.
  // cad corners lists it as --vertex takes it, and says how.
  const auto corners = tachyctl_run(daemon, {"cad", "corners"});
  REQUIRE(corners.code == 0);
  CHECK(corners.out.find("--vertex") != std::string::npos);
  const std::string listed = "6.0000,5.0000,3.0000";
  CHECK(corners.out.find(listed + " m  polygons") != std::string::npos);
  const auto coarse = tachyctl_run(daemon, {"register", "corner", "333", "76", "--vertex", listed, "--dof", "4dof"});
  REQUIRE(coarse.code == 0);
  CHECK(coarse.out.find("3 planes") != std::string::npos);
  const auto fine = json_of(tachyctl_run(daemon, {"--json", "register", "refine", "--samples", "20", "--dof", "4dof"}));
  REQUIRE(fine["state"] == "done");
  CHECK(fine["pose"]["position"][0].get<double>() == doctest::Approx(0.5).epsilon(0.01));
  CHECK(fine["pose"]["position"][1].get<double>() == doctest::Approx(2.2).epsilon(0.003));
  CHECK(fine["samples"].size() == 20);

  const auto station = tachyctl_run(daemon, {"station", "get"});
  CHECK(station.out.find("from register.refine") != std::string::npos);
  CHECK(station.out.find("1σ") != std::string::npos);
  const auto set = json_of(tachyctl_run(daemon, {"--json", "station", "set", "--position", "1,2,3", "--heading", "90"}));
  CHECK(set["pose"]["heading_rad"].get<double>() == doctest::Approx(kPi / 2));
  CHECK(tachyctl_run(daemon, {"station", "set", "--position", "1,2"}).code == 2);
  CHECK(tachyctl_run(daemon, {"station", "clear"}).code == 0);
  // Neither a vertex, a point near it nor faces: a usage error before anything is sent.
  CHECK(tachyctl_run(daemon, {"register", "corner", "333", "76"}).code == 2);
}

TEST_CASE("tachyctl calibrate runs calibrate.dh and saves the refined model as a profile") {
  DaemonFixture daemon;
  std::filesystem::create_directories(daemon.journal_dir());
  const auto saved = daemon.journal_dir() / "refined.json";
  const auto run = tachyctl_run(daemon, {"calibrate", "--samples-per-joint", "6", "--save", saved.string()});
  REQUIRE(run.code == 0);
  CHECK(run.out.find("refined") != std::string::npos);
  CHECK(run.out.find("rank") != std::string::npos);
  std::ifstream in(saved);
  const auto profile = nlohmann::json::parse(in);
  CHECK(profile["base"] == "ms60-like");
  CHECK(profile["kinematics"]["model"] == "dh");
  CHECK(tachyctl_run(daemon, {"calibrate", "--samples-per-joint", "2"}).code == 1);
}


TEST_CASE("tachyctl snapshot saves the camera image as a PNG with its pointing and intrinsics") {
  DaemonFixture daemon;
  std::filesystem::create_directories(daemon.journal_dir());
  const auto file = daemon.journal_dir() / "board.png";
  const auto run = tachyctl_run(daemon, {"--json", "snapshot", "--out", file.string()});
  REQUIRE(run.code == 0);
  const auto r = json_of(run);
  CHECK_FALSE(r.contains("data_base64"));
  CHECK(r["format"] == "png");
  CHECK(r["width_px"].get<int>() > 0);
  CHECK(r["intrinsics"]["fx_px"].get<double>() > 0.0);
  std::ifstream in(file, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(bytes.size() == r["bytes"].get<std::size_t>());
  // The PNG signature (ISO/IEC 15948 §5.2) and the IHDR's width and height, big-endian.
  REQUIRE(bytes.size() > 24);
  CHECK(bytes.substr(0, 8) == std::string("\x89PNG\r\n\x1a\n", 8));
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(bytes[at]) << 24) | (static_cast<unsigned char>(bytes[at + 1]) << 16) |
           (static_cast<unsigned char>(bytes[at + 2]) << 8) | static_cast<unsigned char>(bytes[at + 3]);
  };
  CHECK(be32(16) == r["width_px"].get<unsigned>());
  CHECK(be32(20) == r["height_px"].get<unsigned>());
  const auto human = tachyctl_run(daemon, {"snapshot", "--out", file.string()});
  CHECK(human.out.find("principal point") != std::string::npos);
}

TEST_CASE("tachyctl cad upload of a millimetre model without --unit-scale is refused with advice") {
  DaemonFixture daemon;
  auto scene = sim_hal::make_builtin_scene("lab");
  REQUIRE(std::holds_alternative<sim_hal::Scene>(scene));
  geometry::TriangleMesh mesh = *std::get<sim_hal::Scene>(scene).cad_mesh;
  for (auto& v : mesh.vertices) v *= 1000.0;
  std::filesystem::create_directories(daemon.journal_dir());
  const auto obj = daemon.journal_dir() / "lab_cad_mm.obj";
  std::ofstream(obj) << mesh_io::write_obj(mesh);

  const auto refused = tachyctl_run(daemon, {"cad", "upload", obj.string()});
  CHECK(refused.code == 1);
  CHECK(refused.err.find("[implausible_units]") != std::string::npos);
  CHECK(refused.err.find("advice: ") != std::string::npos);
  CHECK(refused.err.find("mm (unit_scale 0.001)") != std::string::npos);
  const auto scaled = tachyctl_run(daemon, {"cad", "upload", obj.string(), "--unit-scale", "0.001"});
  CHECK(scaled.code == 0);
  CHECK(scaled.out.find("140 triangles") != std::string::npos);
}

TEST_CASE("tachyctl checks what a new user types in the user's unit before anything moves") {
  DaemonFixture daemon;
  const auto off_circle = tachyctl_run(daemon, {"move", "30", "370"});
  CHECK(off_circle.code == 2);
  CHECK(off_circle.err.find("v must be between 0° and 360°, got 370°") != std::string::npos);
  CHECK(off_circle.err.find("face II") != std::string::npos);
  const auto gon = tachyctl_run(daemon, {"--unit", "gon", "move", "30", "450"});
  CHECK(gon.err.find("between 0 gon and 400 gon, got 450 gon") != std::string::npos);
  // A corner is measured in face I.
  const auto corner_two = tachyctl_run(daemon, {"corner", "direct", "30", "200"});
  CHECK(corner_two.code == 2);
  CHECK(corner_two.err.find("v must be between 0° and 180°, got 200°") != std::string::npos);
  const auto radius = tachyctl_run(daemon, {"scan", "circle", "--radius", "50"});
  CHECK(radius.code == 2);
  CHECK(radius.err.find("--radius must be between 0° and 45° (exclusive), got 50°") != std::string::npos);

  // A window across Hz = 0 only when asked for; a large grid only when confirmed.
  const auto wrapped = tachyctl_run(daemon, {"scan", "grid", "--hz-min", "5", "--hz-max", "2", "--v-min", "80",
                                             "--v-max", "100", "--step", "0.5"});
  CHECK(wrapped.code == 2);
  CHECK(wrapped.err.find("span 357°") != std::string::npos);
  CHECK(wrapped.err.find("--wrap") != std::string::npos);
  const auto large = tachyctl_run(daemon, {"scan", "grid", "--hz-min", "0", "--hz-max", "40", "--v-min", "60",
                                           "--v-max", "100", "--step", "0.5", "--wrap"});
  CHECK(large.code == 2);
  CHECK(large.err.find("6561 points") != std::string::npos);
  CHECK(large.err.find("--yes") != std::string::npos);
  const auto across_zero = tachyctl_run(daemon, {"--json", "scan", "grid", "--hz-min", "359", "--hz-max", "1",
                                                 "--v-min", "89", "--v-max", "90", "--step", "1", "--wrap"});
  REQUIRE(across_zero.code == 0);
  CHECK(json_of(across_zero)["points"].size() == 3 * 2);

  // A pixel outside the image is refused before the corner job starts.
  const auto pixel = tachyctl_run(daemon, {"corner", "support_line", "3.57", "87.3", "--face", "lower_left", "--pixel",
                                           "9000", "270"});
  CHECK(pixel.code == 2);
  CHECK(pixel.err.find("outside the camera's 640 x 480 image") != std::string::npos);
  // A path --save cannot write is refused before calibrate.dh runs.
  const auto save = tachyctl_run(daemon, {"calibrate", "--save", "/nonexistent/dir/model.json"});
  CHECK(save.code == 2);
  CHECK(save.err.find("--save: cannot write /nonexistent/dir/model.json: No such file or directory") !=
        std::string::npos);
  const auto jobs = tachyctl_run(daemon, {"--json", "job", "list"});
  CHECK(json_of(jobs)["jobs"].size() == 1);  // only the grid across Hz = 0

  const auto missing = tachyctl_run(daemon, {"cad", "upload", "/nonexistent/building.obj"});
  CHECK(missing.code == 2);
  CHECK(missing.err.find("No such file or directory") != std::string::npos);
}

TEST_CASE("tachyctl flags after the subcommand, EDM modes for jobs, and call holding control") {
  DaemonFixture daemon;
  const auto queued = tachyctl_run(daemon, {"--json", "scan", "circle", "--radius", "1", "--points", "4", "--no-wait",
                                            "--mode", "fast"});
  REQUIRE(queued.code == 0);
  const auto job_id = std::to_string(json_of(queued)["job_id"].get<std::uint64_t>());
  std::string state;
  for (int i = 0; i < 500 && state != "done"; ++i) {
    state = json_of(tachyctl_run(daemon, {"--json", "job", "status", job_id}))["state"].get<std::string>();
    if (state != "done") std::this_thread::sleep_for(5ms);
  }
  REQUIRE(state == "done");
  const auto result = json_of(tachyctl_run(daemon, {"--json", "job", "result", job_id}));
  REQUIRE(result["points"].size() == 4);
  for (const auto& point : result["points"]) CHECK(point["mode"] == "fast");
  const auto scanned =
      json_of(tachyctl_run(daemon, {"--json", "scan", "points", "--targets", "[[30,90]]", "--mode", "average"}));
  REQUIRE(scanned["points"].size() == 1);
  CHECK(scanned["points"][0]["mode"] == "average");

  const auto refused = tachyctl_run(daemon, {"call", "instrument.move", R"({"hz":1,"v":1.5})"});
  CHECK(refused.code == 1);
  CHECK(refused.err.find("call --control instrument.move") != std::string::npos);
  const auto moved = tachyctl_run(daemon, {"--json", "call", "--control", "instrument.move", R"({"hz":1,"v":1.5})"});
  REQUIRE(moved.code == 0);
  CHECK(json_of(moved)["hz"].get<double>() == doctest::Approx(1.0).epsilon(1e-3));

  std::ostringstream out;
  std::ostringstream err;
  CHECK(tachyctl::run({"--connect", "127.0.0.1:1", "ping"}, out, err, false) == 2);
  CHECK(err.str().find("hint: is tachyd running at 127.0.0.1:1") != std::string::npos);
}

TEST_CASE("tachyctl shows the station heading and watched angles in the user's unit") {
  DaemonFixture daemon;
  const auto set =
      tachyctl_run(daemon, {"--unit", "gon", "station", "set", "--position", "1,2,1.5", "--heading", "100"});
  REQUIRE(set.code == 0);
  CHECK(set.out.find("heading 100.00000 gon") != std::string::npos);
  const auto watched = tachyctl_run(daemon, {"--unit", "gon", "watch", "--count", "1", "--rate", "50", "angles"});
  CHECK(watched.code == 0);
  CHECK(watched.out.rfind("angles hz ", 0) == 0);
  CHECK(watched.out.find(" gon  v ") != std::string::npos);
}

TEST_CASE("tachyctl --unit dms takes ddd.mmss and shows degrees, minutes and seconds") {
  DaemonFixture daemon;
  // 30°30'00" = 30.5°, 85°15'36" = 85.26°.
  const auto moved = tachyctl_run(daemon, {"--unit", "dms", "--json", "move", "30.3000", "85.1536"});
  REQUIRE(moved.code == 0);
  const auto reached = json_of(moved);
  CHECK(reached["hz"].get<double>() == doctest::Approx(30.5 * kPi / 180).epsilon(1e-4));
  CHECK(reached["v"].get<double>() == doctest::Approx(85.26 * kPi / 180).epsilon(1e-4));
  const auto shown = tachyctl_run(daemon, {"--unit", "dms", "angles"});
  REQUIRE(shown.code == 0);
  CHECK(shown.out.find("hz: 30°") != std::string::npos);
  CHECK(shown.out.find("v:  85°15'") != std::string::npos);
  // Minutes or seconds of 60 or more are not ddd.mmss.
  const auto bad = tachyctl_run(daemon, {"--unit", "dms", "move", "30.7500", "85"});
  CHECK(bad.code == 2);
  CHECK(bad.err.find("not ddd.mmss") != std::string::npos);
  const auto off_circle = tachyctl_run(daemon, {"--unit", "dms", "move", "30", "370.3000"});
  CHECK(off_circle.err.find("between 0°00'00.0\" and 360°00'00.0\", got 370°30'00.0\"") != std::string::npos);
}

TEST_CASE("tachyctl faces measures in two faces and prints the session summary in the user's unit") {
  DaemonFixture daemon;
  CHECK(tachyctl_run(daemon, {"move", "30", "80"}).code == 0);
  const auto measured = tachyctl_run(daemon, {"faces", "measure"});
  CHECK(measured.code == 0);
  CHECK(measured.out.find("face difference: c ") != std::string::npos);
  CHECK(measured.out.find("journal #") != std::string::npos);
  const auto summary = tachyctl_run(daemon, {"--unit", "gon", "faces", "summary"});
  CHECK(summary.code == 0);
  CHECK(summary.out.find("two-face measurements: 1") != std::string::npos);
  CHECK(summary.out.find("gon") != std::string::npos);
  const auto turned = tachyctl_run(daemon, {"faces", "change"});
  CHECK(turned.code == 0);
}
