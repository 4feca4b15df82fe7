// SPDX-License-Identifier: Apache-2.0
// Wavefront OBJ parser (through tinyobjloader) into a TriangleMesh.
#pragma once

#include <string_view>

#include "tachy/mesh_io/mesh_file.hpp"

namespace tachy::mesh_io {

/// Parses OBJ text. Polygons are triangulated; `usemtl` names become the
/// material names (ids in order of first use; faces before any usemtl get
/// "default"). `mtl_text` is an optional material library (its content is
/// parsed for validity, only names are used). Texture coordinates, normals,
/// lines and points are ignored. Every face index is checked against the
/// vertices defined before it (relative indices included) and every
/// coordinate must be finite; errors name the line.
ParseResult parse_obj(std::string_view obj_text, std::string_view mtl_text = {},
                      const ImportOptions& options = {}, const ParseLimits& limits = {});

}  // namespace tachy::mesh_io
