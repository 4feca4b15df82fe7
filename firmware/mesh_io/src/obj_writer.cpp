// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/obj_writer.hpp"

#include <fmt/core.h>

#include <string>

namespace tachy::mesh_io {

std::string write_obj(const geometry::TriangleMesh& mesh, std::string_view comment,
                      const std::vector<std::string>& material_names) {
  std::string out;
  std::size_t start = 0;
  while (start < comment.size()) {
    const std::size_t end = std::min(comment.find('\n', start), comment.size());
    out += fmt::format("# {}\n", comment.substr(start, end - start));
    start = end + 1;
  }
  for (const auto& v : mesh.vertices) out += fmt::format("v {:.17g} {:.17g} {:.17g}\n", v.x(), v.y(), v.z());
  const bool named = !material_names.empty() && mesh.material_ids.size() == mesh.triangles.size();
  std::uint32_t current = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    if (named) {
      const std::uint32_t id = mesh.material_ids[t];
      if (t == 0 || id != current) {
        out += fmt::format("usemtl {}\n", id < material_names.size() ? material_names[id] : fmt::format("material_{}", id));
        current = id;
      }
    }
    const auto& tri = mesh.triangles[t];
    out += fmt::format("f {} {} {}\n", tri[0] + 1, tri[1] + 1, tri[2] + 1);  // OBJ indices start at 1
  }
  return out;
}

}  // namespace tachy::mesh_io
