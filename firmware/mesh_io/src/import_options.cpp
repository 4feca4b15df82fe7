// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/import_options.hpp"

namespace tachy::mesh_io {

std::optional<UpAxis> up_axis_from_string(std::string_view name) {
  if (name == "z") return UpAxis::z;
  if (name == "y") return UpAxis::y;
  return std::nullopt;
}

std::string_view to_string(UpAxis axis) { return axis == UpAxis::y ? "y" : "z"; }

void apply_import_options(geometry::TriangleMesh& mesh, const ImportOptions& options) {
  for (auto& v : mesh.vertices) {
    v *= options.unit_scale;
    if (options.up_axis == UpAxis::y) v = Eigen::Vector3d(v.x(), -v.z(), v.y());
  }
}

}  // namespace tachy::mesh_io
