// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/mesh_file.hpp"

#include <fmt/format.h>

#include <fstream>
#include <system_error>

#include "tachy/mesh_io/obj.hpp"
#include "tachy/mesh_io/ply.hpp"
#include "tachy/mesh_io/stl.hpp"

namespace tachy::mesh_io {
namespace {

std::string lower(std::string_view text) {
  std::string out(text);
  for (auto& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

/// Reads a whole file, refusing it when larger than max_bytes.
std::variant<std::string, ParseError> read_file(const std::filesystem::path& path, std::uintmax_t max_bytes) {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return ParseError{fmt::format("{}: cannot read: {}", path.string(), ec.message())};
  if (size > max_bytes) {
    return ParseError{fmt::format("{}: {} bytes is larger than the limit of {} bytes", path.string(), size, max_bytes)};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return ParseError{fmt::format("{}: cannot open for reading", path.string())};
  std::string bytes(static_cast<std::size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (in.gcount() != static_cast<std::streamsize>(size)) {
    return ParseError{fmt::format("{}: read {} of {} bytes (file changed while reading?)", path.string(),
                                  in.gcount(), size)};
  }
  return bytes;
}

/// The material libraries an OBJ names (`mtllib a.mtl b.mtl`), concatenated.
/// Missing ones are skipped: material names come from usemtl anyway.
std::variant<std::string, ParseError> read_material_libraries(const std::filesystem::path& obj_path,
                                                              std::string_view obj_text,
                                                              std::uintmax_t max_bytes) {
  std::string libraries;
  std::size_t pos = 0;
  while (pos < obj_text.size()) {
    std::size_t eol = obj_text.find('\n', pos);
    if (eol == std::string_view::npos) eol = obj_text.size();
    std::string_view line = obj_text.substr(pos, eol - pos);
    pos = eol + 1;
    while (!line.empty() && (line.front() == ' ' || line.front() == '\t')) line.remove_prefix(1);
    if (line.substr(0, 7) != "mtllib " && line.substr(0, 7) != "mtllib\t") continue;
    line.remove_prefix(7);
    while (!line.empty()) {
      while (!line.empty() && (line.front() == ' ' || line.front() == '\t' || line.front() == '\r')) line.remove_prefix(1);
      std::size_t end = 0;
      while (end < line.size() && line[end] != ' ' && line[end] != '\t' && line[end] != '\r') ++end;
      if (end == 0) break;
      const auto library = obj_path.parent_path() / std::string(line.substr(0, end));
      line.remove_prefix(end);
      std::error_code ec;
      if (!std::filesystem::is_regular_file(library, ec)) continue;
      auto bytes = read_file(library, max_bytes);
      if (auto* e = std::get_if<ParseError>(&bytes)) return *e;
      libraries += std::get<std::string>(bytes);
      libraries += '\n';
      if (libraries.size() > max_bytes) {
        return ParseError{fmt::format("{}: material libraries exceed {} bytes", obj_path.string(), max_bytes)};
      }
    }
  }
  return libraries;
}

}  // namespace

std::optional<MeshFormat> mesh_format_from_string(std::string_view name) {
  if (name == "obj") return MeshFormat::obj;
  if (name == "stl") return MeshFormat::stl;
  if (name == "ply") return MeshFormat::ply;
  return std::nullopt;
}

std::string_view to_string(MeshFormat format) {
  switch (format) {
    case MeshFormat::obj: return "obj";
    case MeshFormat::stl: return "stl";
    case MeshFormat::ply: return "ply";
  }
  return "obj";
}

std::optional<MeshFormat> mesh_format_from_path(const std::filesystem::path& path) {
  const std::string extension = lower(path.extension().string());
  if (extension.size() < 2) return std::nullopt;
  return mesh_format_from_string(std::string_view(extension).substr(1));
}

ParseResult parse_mesh(std::string_view bytes, MeshFormat format, const ImportOptions& options,
                       const ParseLimits& limits) {
  switch (format) {
    case MeshFormat::obj: return parse_obj(bytes, {}, options, limits);
    case MeshFormat::stl: return parse_stl(bytes, options, limits);
    case MeshFormat::ply: return parse_ply(bytes, options, limits);
  }
  return ParseError{"unknown mesh format"};
}

ParseResult load_mesh_file(const std::filesystem::path& path, const ImportOptions& options,
                           std::optional<MeshFormat> format, std::uintmax_t max_file_bytes,
                           const ParseLimits& limits) {
  if (!format) format = mesh_format_from_path(path);
  if (!format) {
    return ParseError{fmt::format("{}: cannot tell the mesh format from the extension '{}' (expected .obj, .stl or "
                                  ".ply, or name the format)",
                                  path.string(), path.extension().string())};
  }
  auto bytes = read_file(path, max_file_bytes);
  if (auto* e = std::get_if<ParseError>(&bytes)) return *e;
  const std::string& text = std::get<std::string>(bytes);

  ParseResult result = ParseError{};
  if (*format == MeshFormat::obj) {
    auto mtl = read_material_libraries(path, text, max_file_bytes);
    if (auto* e = std::get_if<ParseError>(&mtl)) return *e;
    result = parse_obj(text, std::get<std::string>(mtl), options, limits);
  } else {
    result = parse_mesh(text, *format, options, limits);
  }
  if (auto* e = std::get_if<ParseError>(&result)) e->message = fmt::format("{}: {}", path.string(), e->message);
  return result;
}

}  // namespace tachy::mesh_io
