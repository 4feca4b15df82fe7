// SPDX-License-Identifier: Apache-2.0
// Wavefront OBJ text from a TriangleMesh, so a simulated scene's CAD model
// can be handed to tachyd's cad.load or to any CAD viewer.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "tachy/geometry/triangle_mesh.hpp"

namespace tachy::mesh_io {

/// OBJ text in tachy's frame (metres, z up): `v` lines with 17 significant
/// digits (enough to identify every double; parse_obj reads them back to a
/// few ulp, its parser not being correctly rounded), then `f` lines grouped by `usemtl` when `material_names` names
/// the mesh's material ids. `comment` lines (may be empty) open the file.
std::string write_obj(const geometry::TriangleMesh& mesh, std::string_view comment = {},
                      const std::vector<std::string>& material_names = {});

}  // namespace tachy::mesh_io
