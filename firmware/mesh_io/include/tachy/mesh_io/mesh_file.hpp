// SPDX-License-Identifier: Apache-2.0
// The common result of every mesh parser (OBJ, STL, PLY) and the one entry point
// that reads a mesh file from disk. The parsers themselves (obj.hpp, stl.hpp,
// ply.hpp) work on bytes in memory; only load_mesh_file() touches the file system.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tachy/geometry/triangle_mesh.hpp"
#include "tachy/mesh_io/import_options.hpp"

namespace tachy::mesh_io {

/// A parsed mesh: geometry in tachy's frame (metres, z up, after ImportOptions)
/// and the names of its materials. Invariant: mesh.is_consistent(), every
/// material id indexes material_names, and material_names is never empty
/// (formats without materials yield the single name "default").
struct ParsedMesh {
  geometry::TriangleMesh mesh;
  std::vector<std::string> material_names;
};

/// Why a file was rejected; the message names the line (text formats) or the
/// byte offset (binary formats) and what was wrong there.
struct ParseError {
  std::string message;
};

using ParseResult = std::variant<ParsedMesh, ParseError>;

/// Upper bounds on what a parser accepts, checked before anything is allocated
/// from a count read out of the file.
struct ParseLimits {
  std::size_t max_vertices = 20'000'000;
  std::size_t max_triangles = 20'000'000;
};

enum class MeshFormat { obj, stl, ply };

/// "obj", "stl" or "ply" (lower case), as on a command line.
std::optional<MeshFormat> mesh_format_from_string(std::string_view name);
std::string_view to_string(MeshFormat format);

/// The format named by a path's extension (.obj, .stl, .ply; any letter case).
std::optional<MeshFormat> mesh_format_from_path(const std::filesystem::path& path);

/// Parses bytes already in memory with the given format's parser. For OBJ no
/// material library is read (materials still get their usemtl names).
ParseResult parse_mesh(std::string_view bytes, MeshFormat format,
                       const ImportOptions& options = {}, const ParseLimits& limits = {});

/// Files larger than this are refused before reading: 1 GiB holds a binary STL
/// of about 21 M triangles, just above ParseLimits' default.
inline constexpr std::uintmax_t kMaxMeshFileBytes = std::uintmax_t{1} << 30;

/// Reads and parses a mesh file. The format comes from `format`, or else from
/// the extension. For OBJ, material libraries named by `mtllib` are read from
/// the OBJ's directory when present (same size limit); a missing one is not an
/// error, its materials keep their usemtl names. Errors name the path.
ParseResult load_mesh_file(const std::filesystem::path& path, const ImportOptions& options = {},
                           std::optional<MeshFormat> format = std::nullopt,
                           std::uintmax_t max_file_bytes = kMaxMeshFileBytes,
                           const ParseLimits& limits = {});

}  // namespace tachy::mesh_io
