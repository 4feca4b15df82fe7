// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_cad.hpp"

#include <fmt/format.h>

#include <stdexcept>

namespace tachy::core {

namespace {
nlohmann::json xyz(const Eigen::Vector3d& p) { return {p.x(), p.y(), p.z()}; }
}  // namespace

RegistrationResult<std::shared_ptr<const CadModel>> CadModel::build(geometry::TriangleMesh mesh, std::string source,
                                                                   const geometry::CoplanarMergeOptions& merge) {
  if (mesh.triangles.empty()) return RegistrationError{"invalid_params", "the CAD model has no triangles"};
  if (mesh.triangles.size() > kMaxCadTriangles) {
    return RegistrationError{"invalid_params", fmt::format("the CAD model has {} triangles, more than the limit of {}",
                                                           mesh.triangles.size(), kMaxCadTriangles)};
  }
  if (!mesh.is_consistent()) {
    return RegistrationError{"invalid_params", "the CAD mesh is inconsistent (index out of range or material ids missing)"};
  }
  std::shared_ptr<CadModel> model(new CadModel());
  try {
    model->polygons_ = geometry::merge_coplanar_faces(mesh, merge);
    model->bvh_ = std::make_unique<geometry::Bvh>(mesh);
  } catch (const std::invalid_argument& e) {
    return RegistrationError{"invalid_params", fmt::format("the CAD model cannot be used: {}", e.what())};
  }
  if (model->polygons_.polygons.empty()) {
    return RegistrationError{"invalid_params", "the CAD model has only degenerate (zero-area) triangles"};
  }
  model->min_ = mesh.vertices.front();
  model->max_ = model->min_;
  for (const auto& v : mesh.vertices) {
    model->min_ = model->min_.cwiseMin(v);
    model->max_ = model->max_.cwiseMax(v);
  }
  model->mesh_ = std::move(mesh);
  model->source_ = std::move(source);
  return std::shared_ptr<const CadModel>(std::move(model));
}

std::pair<std::uint32_t, double> CadModel::first_polygon_hit(const geometry::Ray& ray_cad) const {
  const auto hit = bvh_->intersect(ray_cad);
  if (!hit) return {geometry::kNoPolygon, 0.0};
  return {polygons_.polygon_of_triangle[hit->triangle], hit->t_m};
}

nlohmann::json CadModel::summary_json() const {
  return {{"source", source_},
          {"triangles", mesh_.triangles.size()},
          {"vertices", mesh_.vertices.size()},
          {"polygon_count", polygons_.polygons.size()},
          {"bounds_min", xyz(min_)},
          {"bounds_max", xyz(max_)}};
}

nlohmann::json CadModel::polygon_json(std::size_t i, bool with_outline) const {
  const auto& p = polygons_.polygons.at(i);
  nlohmann::json out{{"id", i},
                     {"normal", xyz(p.plane.normal)},
                     {"point", xyz(p.plane.point)},
                     {"area_m2", p.area_m2},
                     {"triangles", p.triangles.size()}};
  if (!with_outline) {
    out["outline_omitted"] = true;
    return out;
  }
  nlohmann::json loops = nlohmann::json::array();
  for (const auto& loop : p.outline_loops) {
    nlohmann::json l = nlohmann::json::array();
    for (const auto& v : loop) l.push_back(xyz(v));
    loops.push_back(std::move(l));
  }
  out["outline"] = std::move(loops);
  return out;
}

}  // namespace tachy::core
