// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/corner_method.hpp"

#include <array>
#include <cmath>
#include <utility>

namespace tachy::core {
namespace {

constexpr std::array<std::pair<CornerMethod, std::string_view>, 7> kMethodNames{{
    {CornerMethod::direct, "direct"},
    {CornerMethod::nearby, "nearby"},
    {CornerMethod::support_point, "support_point"},
    {CornerMethod::support_line, "support_line"},
    {CornerMethod::support_plane, "support_plane"},
    {CornerMethod::robust_line, "robust_line"},
    {CornerMethod::robust_plane, "robust_plane"},
}};

}  // namespace

std::string_view to_string(CornerMethod method) {
  for (const auto& [m, name] : kMethodNames) {
    if (m == method) return name;
  }
  return "unknown";
}

std::optional<CornerMethod> corner_method_from_string(std::string_view name) {
  for (const auto& [m, n] : kMethodNames) {
    if (n == name) return m;
  }
  return std::nullopt;
}

const std::vector<CornerMethod>& all_corner_methods() {
  static const std::vector<CornerMethod> methods = [] {
    std::vector<CornerMethod> out;
    for (const auto& entry : kMethodNames) out.push_back(entry.first);
    return out;
  }();
  return methods;
}

bool is_line_method(CornerMethod m) { return m == CornerMethod::support_line || m == CornerMethod::robust_line; }
bool is_plane_method(CornerMethod m) { return m == CornerMethod::support_plane || m == CornerMethod::robust_plane; }
bool is_robust_method(CornerMethod m) { return m == CornerMethod::robust_line || m == CornerMethod::robust_plane; }

std::optional<CornerFace> corner_face_from_string(std::string_view name) {
  if (name == "lower_left") return CornerFace{-1, +1};
  if (name == "lower_right") return CornerFace{+1, +1};
  if (name == "upper_left") return CornerFace{-1, -1};
  if (name == "upper_right") return CornerFace{+1, -1};
  return std::nullopt;
}

std::string to_string(const CornerFace& face) {
  return std::string(face.v_side > 0 ? "lower" : "upper") + (face.hz_side > 0 ? "_right" : "_left");
}

double SensorUncertainty::distance_sigma_m(double distance_m) const {
  return std::hypot(distance_ua_m, distance_m * distance_up);
}

double BeamFootprint::radius_m(double distance_m) const {
  return exit_radius_m + std::abs(distance_m) * std::tan(half_divergence_rad);
}

std::string_view to_string(CornerShotRole role) {
  switch (role) {
    case CornerShotRole::target: return "target";
    case CornerShotRole::probe: return "probe";
    case CornerShotRole::nearby: return "nearby";
    case CornerShotRole::profile: return "profile";
    case CornerShotRole::support: return "support";
    case CornerShotRole::edge: return "edge";
    case CornerShotRole::check: return "check";
  }
  return "unknown";
}

}  // namespace tachy::core
