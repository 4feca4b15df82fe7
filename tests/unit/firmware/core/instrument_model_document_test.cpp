// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/instrument_model_document.hpp"

#include <doctest/doctest.h>

#include <string>

#include "tachy/core/calibration_model.hpp"
#include "tachy/geometry/dh_chain.hpp"

using namespace tachy;
using core::InstalledModel;

namespace {

InstalledModel exemplary() {
  core::ModelOrigin origin;
  origin.source = "calibrate.dh";
  origin.job_id = 7;
  origin.installed_utc = "2026-12-24T19:00:00.000Z";
  origin.residuals = {{"refined", {{"mean_m", 1e-9}}}};
  return core::installed_chain(geometry::exemplary_device_dh_model(), origin);
}

std::string refusal(const std::string& text) {
  auto parsed = core::parse_model_document(text);
  REQUIRE(std::holds_alternative<std::string>(parsed));
  return std::get<std::string>(parsed);
}

}  // namespace

TEST_CASE("a model document round-trips bit for bit with its id and origin") {
  const InstalledModel model = exemplary();
  CHECK(model.id.rfind("dh-", 0) == 0);
  CHECK(model.id.size() == 11);
  const std::string text = core::model_document(model).dump(2);
  auto parsed = core::parse_model_document(text);
  REQUIRE(std::holds_alternative<InstalledModel>(parsed));
  const auto& back = std::get<InstalledModel>(parsed);
  CHECK(back.id == model.id);
  CHECK(back.origin.source == "calibrate.dh");
  CHECK(back.origin.job_id == 7);
  CHECK(back.origin.installed_utc == "2026-12-24T19:00:00.000Z");
  CHECK(back.origin.residuals == model.origin.residuals);
  REQUIRE(back.model.chain().has_value());
  const geometry::Polar reading{1.1, 1.3, 87.5};
  CHECK((back.model.point(reading) - model.model.point(reading)).norm() == 0.0);
  CHECK(core::dh_chain_json(*back.model.chain()) == core::dh_chain_json(*model.model.chain()));
}

TEST_CASE("the identity document round-trips") {
  auto parsed = core::parse_model_document(core::model_document(core::identity_model()).dump());
  REQUIRE(std::holds_alternative<InstalledModel>(parsed));
  CHECK(std::get<InstalledModel>(parsed).model.is_identity());
  CHECK(std::get<InstalledModel>(parsed).id == "identity");
}

TEST_CASE("a truncated document is refused") {
  const std::string text = core::model_document(exemplary()).dump(2);
  for (std::size_t keep : {std::size_t{0}, std::size_t{1}, text.size() / 2, text.size() - 1}) {
    CHECK(refusal(text.substr(0, keep)).find("not valid JSON") != std::string::npos);
  }
}

TEST_CASE("a document of another version or format is refused") {
  auto document = core::model_document(exemplary());
  CHECK(document["version"] == 2);
  document["version"] = 3;
  CHECK(refusal(document.dump()).find("version 3 is not one this firmware reads (1 to 2)") != std::string::npos);
  document["version"] = 0;
  CHECK(refusal(document.dump()).find("version 0") != std::string::npos);
  document["version"] = "2";
  CHECK(refusal(document.dump()).find("version \"2\"") != std::string::npos);
  document["version"] = 2;
  document["format"] = "tachy.profile";
  CHECK(refusal(document.dump()).find("format") != std::string::npos);
}

TEST_CASE("non-finite or missing parameters are refused naming the field") {
  auto document = core::model_document(exemplary());
  auto with = [&](auto edit) {
    auto copy = document;
    edit(copy);
    return refusal(copy.dump());
  };
  // JSON has no NaN: a NaN written by a careless tool arrives as null or as text.
  CHECK(with([](auto& d) { d["dh"]["links"][1]["a_m"] = nullptr; }) == "dh.links[1].a_m is not a finite number");
  CHECK(with([](auto& d) { d["dh"]["links"][0]["alpha_rad"] = "NaN"; }) ==
        "dh.links[0].alpha_rad is not a finite number");
  CHECK(with([](auto& d) { d["dh"]["base"]["t_m"][2] = nullptr; }) == "dh.base.t_m[2] is not a finite number");
  CHECK(with([](auto& d) { d["dh"]["edm_tool"].erase("rotation"); }) == "dh.edm_tool.rotation is missing");
  CHECK(with([](auto& d) { d["dh"]["links"].erase(1); }) == "dh.links is not an array of 2 links");
  CHECK(with([](auto& d) { d["dh"]["camera_tool"]["rotation"][0][0] = 2.0; }).find("camera") != std::string::npos);
}

TEST_CASE("a document whose id does not match its chain is refused") {
  auto document = core::model_document(exemplary());
  document["dh"]["links"][0]["d_m"] = document["dh"]["links"][0]["d_m"].get<double>() + 1e-6;
  CHECK(refusal(document.dump()).find("does not match the chain") != std::string::npos);
  auto identity = core::model_document(core::identity_model());
  identity["id"] = "dh-00000000";
  CHECK(refusal(identity.dump()).find("does not match kind identity") != std::string::npos);
}

namespace {

core::ParameterCovariance diagonal_covariance() {
  core::ParameterCovariance c;
  c.parameters = {core::calibration_index::kBaseRotation, core::calibration_index::kEdmTranslation + 2};
  c.matrix = Eigen::Vector2d(4e-12, 9e-10).asDiagonal();
  c.sigma0_m = 2e-6;
  c.degrees_of_freedom = 520;
  return c;
}

}  // namespace

TEST_CASE("a version 1 document still loads and its model adds no covariance") {
  auto document = core::model_document(exemplary());
  document["version"] = 1;
  auto parsed = core::parse_model_document(document.dump());
  REQUIRE(std::holds_alternative<InstalledModel>(parsed));
  const auto& model = std::get<InstalledModel>(parsed);
  CHECK(model.id == exemplary().id);
  CHECK_FALSE(model.covariance.has_value());
  CHECK(core::model_point_covariance(model, {0.3, 1.2, 50.0}) == Eigen::Matrix3d::Zero());
  // A version 1 document never had a covariance: one that claims it is damaged.
  document["covariance"] = core::parameter_covariance_json(diagonal_covariance());
  CHECK(refusal(document.dump()).find("not part of a version 1 document") != std::string::npos);
}

TEST_CASE("a model with its covariance round-trips and the covariance is checked on load") {
  const auto base = exemplary();
  const InstalledModel model = core::installed_chain(*base.model.chain(), base.origin, diagonal_covariance());
  CHECK(model.id == base.id);  // the id names the chain alone
  const auto document = core::model_document(model);
  auto parsed = core::parse_model_document(document.dump(2));
  REQUIRE(std::holds_alternative<InstalledModel>(parsed));
  const auto& back = std::get<InstalledModel>(parsed);
  REQUIRE(back.covariance.has_value());
  CHECK(back.covariance->matrix == model.covariance->matrix);
  const geometry::Polar reading{0.3, 1.2, 50.0};
  const Eigen::Matrix3d term = core::model_point_covariance(back, reading);
  CHECK(term == core::model_point_covariance(model, reading));
  CHECK(term.trace() > 0.0);
  CHECK(core::model_point_covariance(core::identity_model(), reading) == Eigen::Matrix3d::Zero());

  auto with = [&](auto edit) {
    auto copy = document;
    edit(copy);
    return refusal(copy.dump());
  };
  CHECK(with([](auto& d) { d["covariance"]["matrix"][0][1] = 1e-6; }).find("symmetric") != std::string::npos);
  CHECK(with([](auto& d) { d["covariance"]["matrix"][1][1] = -1.0; }).find("negative") != std::string::npos);
  CHECK(with([](auto& d) { d["covariance"]["parameters"].push_back("link1.a"); }).find("rows") != std::string::npos);
  CHECK(with([](auto& d) { d["covariance"] = 3; }).find("not an object") != std::string::npos);
  auto identity = core::model_document(core::identity_model());
  identity["covariance"] = document["covariance"];
  CHECK(refusal(identity.dump()) == "kind identity carries no covariance");
  CHECK_THROWS_AS(core::installed_chain(*base.model.chain(), base.origin, core::ParameterCovariance{}),
                  std::invalid_argument);
}
