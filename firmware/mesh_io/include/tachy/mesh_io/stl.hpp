// SPDX-License-Identifier: Apache-2.0
// STL parser (binary and ASCII) into an indexed TriangleMesh.
#pragma once

#include <string_view>

#include "tachy/mesh_io/mesh_file.hpp"

namespace tachy::mesh_io {

/// Parses an STL file's bytes. A file whose size is exactly 84 + 50·n bytes for
/// the triangle count n in its header is binary, even when its header begins
/// with "solid" (some exporters write that); otherwise a file beginning with
/// "solid" is ASCII, and anything else is rejected. Vertices with bit-identical
/// coordinates are merged (−0 and +0 count as equal), so triangles sharing an
/// edge share its vertex indices. Stored facet normals are ignored: the winding
/// defines the front side. One material, "default".
ParseResult parse_stl(std::string_view bytes, const ImportOptions& options = {},
                      const ParseLimits& limits = {});

}  // namespace tachy::mesh_io
