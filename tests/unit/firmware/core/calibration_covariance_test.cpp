// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/calibration_covariance.hpp"

#include <doctest/doctest.h>

#include <cmath>

#include "calibration_test_support.hpp"
#include "tachy/core/calibration_extraction.hpp"
#include "tachy/core/calibration_model.hpp"
#include "tachy/core/calibration_refinement.hpp"
#include "tachy/geometry/point_transfer.hpp"

using namespace tachy;
using namespace tachy::core;
using core::test::record_plan;
using core::test::telescope_camera;

namespace {

std::vector<CalibrationRequest> estimation_plan() {
  CalibrationPlanOptions o;
  o.samples_per_joint = 15;
  o.cross_validation_hz_steps = 0;
  o.cross_validation_v_steps = 0;
  return calibration_plan(o);
}

RefinementResult refined(const geometry::DhModel& truth, core::test::AngleNoise noise, unsigned seed) {
  const auto camera = telescope_camera();
  const auto samples = record_plan(truth, camera, estimation_plan(), noise, seed);
  const auto greedy = extract_dh_model(samples, camera);
  REQUIRE(greedy.has_value());
  auto out = refine_model(greedy->model, camera, samples);
  REQUIRE(out.has_value());
  return *out;
}

ParameterCovariance unit_covariance(std::vector<int> parameters) {
  ParameterCovariance c;
  c.matrix = Eigen::MatrixXd::Identity(static_cast<Eigen::Index>(parameters.size()),
                                       static_cast<Eigen::Index>(parameters.size()));
  c.parameters = std::move(parameters);
  c.sigma0_m = 1e-6;
  c.degrees_of_freedom = 10;
  return c;
}

}  // namespace

TEST_CASE("the templated EDM point is the chain's IP_DIST") {
  const auto chain = geometry::exemplary_device_dh_model();
  const auto at = parameters_from_model(chain);
  for (const geometry::JointAngles q : {geometry::JointAngles{0.3, 1.2}, geometry::JointAngles{4.0, 2.0}}) {
    const Eigen::Vector3d expected = geometry::point_from_distance(chain, q, 57.0);
    CHECK((calibration_detail::edm_point<double>(at, at.p, q, 57.0) - expected).norm() < 1e-12);
  }
}

TEST_CASE("the model term of a point is J_p Sigma_p J_p transposed with the exact Jacobian") {
  const auto chain = geometry::exemplary_device_dh_model();
  const geometry::Polar reading{0.7, 1.4, 80.0};
  const auto at = parameters_from_model(chain);
  for (int index : {calibration_index::kBaseRotation + 1, calibration_index::kLink1 + calibration_index::kAlpha,
                    calibration_index::kEdmTranslation + 2, calibration_index::kEdmRotation}) {
    CAPTURE(index);
    // With Σ_p = e_k e_kᵀ the term is j_k j_kᵀ: compare j_k with central differences.
    const Eigen::Matrix3d term = model_point_covariance(chain, unit_covariance({index}), reading);
    constexpr double h = 1e-6;
    CalibrationParameters plus = at, minus = at;
    plus.p[index] += h;
    minus.p[index] -= h;
    const Eigen::Vector3d j = (geometry::point_from_distance(model_from_parameters(plus),
                                                             {reading.hz_rad, reading.v_rad}, reading.distance_m) -
                               geometry::point_from_distance(model_from_parameters(minus),
                                                             {reading.hz_rad, reading.v_rad}, reading.distance_m)) /
                              (2 * h);
    CHECK((term - j * j.transpose()).norm() <= 1e-6 * std::max(1.0, j.squaredNorm()));
  }
}

TEST_CASE("refinement states a covariance over the free parameters that grows with the noise") {
  const auto camera = telescope_camera();
  const auto truth = with_conventional_edm_roll(geometry::exemplary_device_dh_model(), camera);
  const RefinementResult noisy = refined(truth, core::test::ms60_noise(), 7);
  REQUIRE(noisy.covariance.has_value());
  const ParameterCovariance& c = *noisy.covariance;
  CHECK(c.parameters == noisy.identifiability.free);
  CHECK(c.parameters.size() == 20);
  const int residuals = 18 * static_cast<int>(estimation_plan().size());
  CHECK(c.degrees_of_freedom == residuals - 20);
  CHECK_FALSE(check_parameter_covariance(c).has_value());
  // σ₀ is the residual RMS scaled by m / (m − n).
  CHECK(c.sigma0_m == doctest::Approx(noisy.final_rms_m * std::sqrt(double(residuals) / c.degrees_of_freedom)));
  const geometry::Polar far{1.0, 1.5, 100.0};
  const double noisy_sigma = std::sqrt(model_point_covariance(noisy.model, c, far).trace());
  const RefinementResult clean = refined(truth, {}, 7);
  REQUIRE(clean.covariance.has_value());
  const double clean_sigma = std::sqrt(model_point_covariance(clean.model, *clean.covariance, far).trace());
  MESSAGE("model sigma at 100 m: ms60 noise ", noisy_sigma, " m, noise-free ", clean_sigma, " m; sigma0 ", c.sigma0_m,
          " m");
  CHECK(noisy_sigma > 1e-6);
  CHECK(clean_sigma < 1e-9);
  // The stated σ is of the size of the model's true error there (a single
  // realisation: within a factor of 10 either way).
  const double error = (geometry::point_from_distance(noisy.model, {far.hz_rad, far.v_rad}, far.distance_m) -
                        geometry::point_from_distance(truth, {far.hz_rad, far.v_rad}, far.distance_m))
                           .norm();
  MESSAGE("model error at 100 m ", error, " m");
  CHECK(error < 10 * noisy_sigma);
}

TEST_CASE("a covariance that is not one is refused naming what is wrong") {
  const ParameterCovariance good = unit_covariance({0, 1, 2});
  CHECK_FALSE(check_parameter_covariance(good).has_value());
  auto refused = [&](auto edit) {
    ParameterCovariance c = good;
    edit(c);
    const auto error = check_parameter_covariance(c);
    REQUIRE(error.has_value());
    return *error;
  };
  CHECK(refused([](auto& c) { c.parameters = {}; }).find("empty") != std::string::npos);
  CHECK(refused([](auto& c) { c.parameters = {0, 1, 1}; }).find("twice") != std::string::npos);
  CHECK(refused([](auto& c) { c.parameters = {0, 1, 26}; }).find("unknown") != std::string::npos);
  CHECK(refused([](auto& c) { c.parameters = {0, 1}; }).find("3 × 3, not 2 × 2") != std::string::npos);
  CHECK(refused([](auto& c) { c.matrix(1, 2) = std::nan(""); }).find("finite") != std::string::npos);
  CHECK(refused([](auto& c) { c.matrix(0, 2) = 0.5; }).find("symmetric") != std::string::npos);
  CHECK(refused([](auto& c) { c.matrix(1, 1) = -1.0; }).find("negative variance") != std::string::npos);
  CHECK(refused([](auto& c) {
          c.matrix(0, 1) = 0.9;
          c.matrix(1, 0) = 0.9;
          c.matrix(0, 2) = 0.9;
          c.matrix(2, 0) = 0.9;
          c.matrix(1, 2) = -0.9;
          c.matrix(2, 1) = -0.9;
        }).find("positive semi-definite") != std::string::npos);
  CHECK(refused([](auto& c) { c.sigma0_m = -1.0; }).find("sigma0_m") != std::string::npos);
  CHECK(refused([](auto& c) { c.degrees_of_freedom = 0; }).find("degrees_of_freedom") != std::string::npos);
  // Rounding is not damage: an asymmetry of 1e-12 relative passes.
  ParameterCovariance rounded = good;
  rounded.matrix(0, 1) = 1e-12;
  CHECK_FALSE(check_parameter_covariance(rounded).has_value());
}

TEST_CASE("a covariance round-trips through JSON exactly and a damaged one is refused") {
  const auto camera = telescope_camera();
  const auto truth = with_conventional_edm_roll(geometry::exemplary_device_dh_model(), camera);
  const ParameterCovariance c = *refined(truth, core::test::ms60_noise(), 11).covariance;
  const auto json = parameter_covariance_json(c);
  CHECK(json["parameters"][0] == "base.r_x");
  auto back = parameter_covariance_from_json(nlohmann::json::parse(json.dump()));
  REQUIRE(std::holds_alternative<ParameterCovariance>(back));
  const auto& read = std::get<ParameterCovariance>(back);
  CHECK(read.parameters == c.parameters);
  CHECK(read.matrix == c.matrix);
  CHECK(read.sigma0_m == c.sigma0_m);
  CHECK(read.degrees_of_freedom == c.degrees_of_freedom);
  auto refusal = [&](auto edit) {
    auto copy = json;
    edit(copy);
    auto parsed = parameter_covariance_from_json(copy);
    REQUIRE(std::holds_alternative<std::string>(parsed));
    return std::get<std::string>(parsed);
  };
  CHECK(refusal([](auto& j) { j.erase("matrix"); }) == "covariance.matrix is missing");
  CHECK(refusal([](auto& j) { j["parameters"][3] = "base.r_w"; }).find("parameters[3]") != std::string::npos);
  CHECK(refusal([](auto& j) { j["matrix"][2][5] = "x"; }) == "covariance.matrix[2][5] is not a finite number");
  CHECK(refusal([](auto& j) { j["matrix"].erase(0); }).find("rows") != std::string::npos);
  CHECK(refusal([](auto& j) {
          j["matrix"][2][5] = j["matrix"][2][5].template get<double>() + 1.0;
        }).find("symmetric") != std::string::npos);
  CHECK(refusal([](auto& j) { j["degrees_of_freedom"] = 1.5; }).find("integer") != std::string::npos);
}
