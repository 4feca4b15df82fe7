// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/obj.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <string>

#define TINYOBJLOADER_IMPLEMENTATION
#include <tiny_obj_loader.h>

namespace tachy::mesh_io {
namespace {

/// What the pre-scan learned: tinyobjloader tolerates bad indices (it warns
/// and, while triangulating, may read out of bounds), so every line is
/// checked here first, with its line number, before tinyobjloader sees it.
/// And tinyobjloader sees only what was checked: `sanitized` holds the
/// vertex, face (vertex indices only) and usemtl lines, one line per input
/// line — the other statements are ignored by tachy anyway, and some of
/// them reach undefined behaviour in tinyobjloader (a `vw` joint id beyond
/// int, found by fuzzing).
struct ObjScan {
  std::size_t vertex_count = 0;
  std::size_t triangle_count = 0;
  std::vector<std::string> usemtl_names;  // in order of first use
  std::string sanitized;
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && is_blank(line[i])) ++i;
    const std::size_t start = i;
    while (i < line.size() && !is_blank(line[i])) ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::variant<ObjScan, ParseError> scan(std::string_view text, const ParseLimits& limits) {
  ObjScan result;
  std::size_t pos = 0;
  std::size_t line_number = 0;
  while (pos < text.size()) {
    // Lines end in \n, \r\n or a lone \r, as tinyobjloader reads them.
    std::size_t eol = text.find_first_of("\r\n", pos);
    if (eol == std::string_view::npos) eol = text.size();
    const std::string_view line = text.substr(pos, eol - pos);
    pos = eol + ((eol + 1 < text.size() && text[eol] == '\r' && text[eol + 1] == '\n') ? 2 : 1);
    ++line_number;
    const auto error = [&](std::string_view what) {
      return ParseError{fmt::format("OBJ line {}: {}", line_number, what)};
    };
    if (line.find('\0') != std::string_view::npos) return error("contains a NUL byte");
    const auto words = split_words(line);
    const std::size_t line_start = result.sanitized.size();
    result.sanitized += '\n';
    if (words.empty()) continue;
    if (words[0] == "v") {
      if (words.size() < 4) return error("a vertex needs three coordinates");
      for (std::size_t i = 1; i <= 3; ++i) {
        std::string_view token = words[i];
        if (token.front() == '+') token.remove_prefix(1);
        double value = 0.0;
        const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
        if (ec != std::errc{} || end != token.data() + token.size()) {
          return error(fmt::format("vertex coordinate '{}' is not a number", words[i]));
        }
        if (!std::isfinite(value)) return error(fmt::format("vertex coordinate '{}' is not finite", words[i]));
      }
      if (++result.vertex_count > limits.max_vertices) {
        return error(fmt::format("more than the limit of {} vertices", limits.max_vertices));
      }
      result.sanitized.insert(line_start, fmt::format("v {} {} {}", words[1], words[2], words[3]));
    } else if (words[0] == "f") {
      if (words.size() < 4) return error(fmt::format("a face needs at least 3 vertices, this one has {}", words.size() - 1));
      for (std::size_t i = 1; i < words.size(); ++i) {
        const std::string_view token = words[i];
        const std::string_view index_text = token.substr(0, token.find('/'));
        long long index = 0;
        const auto [end, ec] = std::from_chars(index_text.data(), index_text.data() + index_text.size(), index);
        if (ec != std::errc{} || end != index_text.data() + index_text.size()) {
          return error(fmt::format("face vertex '{}' does not start with an integer index", token));
        }
        const auto defined = static_cast<long long>(result.vertex_count);
        if (index == 0) return error("face vertex index 0 (OBJ indices start at 1)");
        if (index > defined || (index < 0 && -index > defined)) {
          return error(fmt::format("face vertex index {} out of range: {} vertices are defined before this line",
                                   index, defined));
        }
      }
      std::string face = "f";
      for (std::size_t i = 1; i < words.size(); ++i) {
        face += ' ';
        face += words[i].substr(0, words[i].find('/'));
      }
      result.sanitized.insert(line_start, face);
      result.triangle_count += words.size() - 3;
      if (result.triangle_count > limits.max_triangles) {
        return error(fmt::format("more than the limit of {} triangles", limits.max_triangles));
      }
    } else if (words[0] == "usemtl") {
      // tinyobjloader takes the name up to the first blank, as here.
      if (words.size() < 2) return error("'usemtl' without a material name");
      const std::string name(words[1]);
      if (std::find(result.usemtl_names.begin(), result.usemtl_names.end(), name) == result.usemtl_names.end()) {
        result.usemtl_names.push_back(name);
      }
      result.sanitized.insert(line_start, "usemtl " + name);
    }
  }
  return result;
}

}  // namespace

ParseResult parse_obj(std::string_view obj_text, std::string_view mtl_text, const ImportOptions& options,
                      const ParseLimits& limits) {
  auto scanned = scan(obj_text, limits);
  if (auto* e = std::get_if<ParseError>(&scanned)) return *e;
  const ObjScan& info = std::get<ObjScan>(scanned);

  // Every usemtl name gets a material, defined or not, so that tinyobjloader
  // keeps per-face material ids; names defined twice keep the first definition.
  std::string mtl(mtl_text);
  for (const auto& name : info.usemtl_names) mtl += fmt::format("\nnewmtl {}\n", name);

  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = false;
  tinyobj::ObjReader reader;
  // tinyobjloader reads the material text only when the OBJ names a library,
  // so one is named first (later mtllib lines then read nothing more).
  if (!reader.ParseFromString("mtllib tachy.mtl\n" + info.sanitized, mtl, config)) {
    return ParseError{fmt::format("OBJ: {}", reader.Error())};
  }
  const auto& attrib = reader.GetAttrib();
  if (attrib.vertices.size() != 3 * info.vertex_count) {
    return ParseError{fmt::format("OBJ: found {} vertices where {} 'v' lines were counted (malformed vertex lines?)",
                                  attrib.vertices.size() / 3, info.vertex_count)};
  }

  ParsedMesh out;
  out.mesh.vertices.reserve(info.vertex_count);
  for (std::size_t i = 0; i < info.vertex_count; ++i) {
    const Eigen::Vector3d p(attrib.vertices[3 * i], attrib.vertices[3 * i + 1], attrib.vertices[3 * i + 2]);
    if (!p.allFinite()) return ParseError{fmt::format("OBJ: vertex {} is not finite", i + 1)};
    out.mesh.vertices.push_back(p);
  }

  // Material ids of tinyobjloader (−1: none) to ids in order of first use.
  const auto& materials = reader.GetMaterials();
  std::map<int, std::uint32_t> id_of;
  const auto material_id = [&](int tiny_id) {
    const auto [it, inserted] = id_of.try_emplace(tiny_id, static_cast<std::uint32_t>(out.material_names.size()));
    if (inserted) {
      const bool named = tiny_id >= 0 && static_cast<std::size_t>(tiny_id) < materials.size();
      out.material_names.push_back(named ? materials[static_cast<std::size_t>(tiny_id)].name : "default");
    }
    return it->second;
  };

  for (const auto& shape : reader.GetShapes()) {
    const auto& mesh = shape.mesh;
    std::size_t offset = 0;
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      const std::size_t n = mesh.num_face_vertices[f];
      if (n != 3 || offset + 3 > mesh.indices.size()) {
        return ParseError{fmt::format("OBJ: shape '{}' face {} was not triangulated ({} vertices)", shape.name, f, n)};
      }
      geometry::TriangleIndices tri{};
      for (std::size_t k = 0; k < 3; ++k) {
        const int index = mesh.indices[offset + k].vertex_index;
        if (index < 0 || static_cast<std::size_t>(index) >= info.vertex_count) {
          return ParseError{fmt::format("OBJ: shape '{}' face {}: vertex index {} out of range", shape.name, f, index)};
        }
        tri[k] = static_cast<std::uint32_t>(index);
      }
      out.mesh.triangles.push_back(tri);
      const int tiny_material = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      out.mesh.material_ids.push_back(material_id(tiny_material));
      offset += n;
    }
  }
  if (out.material_names.empty()) out.material_names.push_back("default");
  apply_import_options(out.mesh, options);
  return out;
}

}  // namespace tachy::mesh_io
