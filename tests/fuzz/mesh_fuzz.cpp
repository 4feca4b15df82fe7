// SPDX-License-Identifier: Apache-2.0
// The mesh loaders (OBJ, STL, PLY) on arbitrary bytes: a clear error or a
// valid mesh, never a crash, a hang or an allocation the input cannot justify.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "tachy/mesh_io/mesh_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  using tachy::mesh_io::MeshFormat;
  // The first byte picks the format, so one corpus covers all three parsers.
  const MeshFormat formats[] = {MeshFormat::obj, MeshFormat::stl, MeshFormat::ply};
  const MeshFormat format = formats[data[0] % 3];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  const auto parsed = tachy::mesh_io::parse_mesh(bytes, format);
  if (const auto* loaded = std::get_if<tachy::mesh_io::ParsedMesh>(&parsed)) {
    // Whatever loads must be usable: indices in range, finite coordinates.
    if (!loaded->mesh.is_consistent()) std::abort();
    for (const auto& vertex : loaded->mesh.vertices) {
      if (!vertex.allFinite()) std::abort();
    }
  }
  return 0;
}
