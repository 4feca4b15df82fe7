// SPDX-License-Identifier: Apache-2.0
// Stanford PLY parser (ascii, binary_little_endian, binary_big_endian).
#pragma once

#include <string_view>

#include "tachy/mesh_io/mesh_file.hpp"

namespace tachy::mesh_io {

/// Parses a PLY file's bytes. Needs `element vertex` with scalar x, y, z
/// properties (any numeric type; others are skipped by their declared type) and
/// reads `element face` with a list property `vertex_indices` (or
/// `vertex_index`) of any integer count and index types; polygons are
/// fan-triangulated (convex polygons assumed). Other elements are skipped.
/// Errors name the line of the file (header, ascii data) or the byte offset
/// (binary data). One material, "default".
ParseResult parse_ply(std::string_view bytes, const ImportOptions& options = {},
                      const ParseLimits& limits = {});

}  // namespace tachy::mesh_io
