// SPDX-License-Identifier: Apache-2.0
// cad.load / cad.upload refuse a model whose size no building has in the unit
// it was read in (the lab's CAD model in millimetres, read as metres), say
// what was assumed and what would fit, and change nothing; the same file with
// an explicit unit_scale loads.
#include <doctest/doctest.h>

#include <fstream>

#include "daemon_fixture.hpp"
#include "tachy/mesh_io/obj_writer.hpp"
#include "tachy/protocol/base64.hpp"
#include "tachy/sim/scene.hpp"
#include "tachy/sim/scene_library.hpp"

using namespace tachy;
using testing::DaemonFixture;
using testing::error_code_of;
using testing::expect_ok;

namespace {

std::string lab_cad_obj(double file_units_per_metre) {
  auto scene = sim::make_builtin_scene("lab");
  REQUIRE(std::holds_alternative<sim::Scene>(scene));
  geometry::TriangleMesh mesh = *std::get<sim::Scene>(scene).cad_mesh;
  for (auto& v : mesh.vertices) v *= file_units_per_metre;
  return mesh_io::write_obj(mesh, "lab CAD");
}

std::filesystem::path write_temp(const DaemonFixture& daemon, const std::string& name, const std::string& text) {
  std::filesystem::create_directories(daemon.journal_dir());
  const auto path = daemon.journal_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

}  // namespace

TEST_CASE("a millimetre model without unit_scale is refused with advice, and with unit_scale 0.001 it loads") {
  DaemonFixture daemon;
  auto client = daemon.connect();
  expect_ok(client->call("control.acquire"));
  const auto metres = write_temp(daemon, "lab_m.obj", lab_cad_obj(1.0));
  const auto loaded = expect_ok(client->call("cad.load", {{"path", metres.string()}}));
  CHECK(loaded["origin"]["units"]["unit_scale_given"] == false);
  CHECK(loaded["origin"]["units"]["plausible"] == true);

  const auto mm = write_temp(daemon, "lab_mm.obj", lab_cad_obj(1000.0));
  const auto refused = client->call("cad.load", {{"path", mm.string()}});
  REQUIRE(error_code_of(refused) == "implausible_units");
  const auto& error = std::get<protocol_client::CallError>(refused);
  CHECK(error.code == -32024);
  CHECK(error.data["units"]["extent_m"][2].get<double>() == doctest::Approx(3000.0));
  CHECK(error.data["units"]["integrity"]["failed"][0] == "model_height");
  CHECK(error.data["advice"].get<std::string>().find("mm (unit_scale 0.001)") != std::string::npos);
  // Nothing changed: the metre model is still the current one.
  CHECK(expect_ok(client->call("cad.info", {{"polygons", 0}}))["source"] == metres.string());

  // The same refusal for an upload.
  const auto upload = client->call(
      "cad.upload", {{"format", "obj"}, {"data_base64", protocol::base64_encode(lab_cad_obj(1000.0))}});
  CHECK(error_code_of(upload) == "implausible_units");
  CHECK(expect_ok(client->call("cad.info", {{"polygons", 0}}))["source"] == metres.string());

  // Given explicitly, the unit is the user's: the millimetre file loads at its true size.
  const auto scaled = expect_ok(client->call("cad.load", {{"path", mm.string()}, {"unit_scale", 0.001}}));
  CHECK(scaled["bounds_max"][0].get<double>() == doctest::Approx(6.0));
  CHECK(scaled["origin"]["units"]["unit_scale_given"] == true);
  CHECK(scaled["origin"]["units"]["plausible"] == true);
  // unit_scale 1 given explicitly loads even the implausible size: the user said so, and the answer says it.
  const auto forced = expect_ok(client->call("cad.load", {{"path", mm.string()}, {"unit_scale", 1.0}}));
  CHECK(forced["origin"]["units"]["plausible"] == false);
}
