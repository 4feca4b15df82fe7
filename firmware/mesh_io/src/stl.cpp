// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/stl.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <optional>
#include <unordered_map>

namespace tachy::mesh_io {
namespace {

constexpr std::size_t kHeaderBytes = 80;
constexpr std::size_t kCountBytes = 4;
constexpr std::size_t kRecordBytes = 50;  // normal, 3 vertices (12 float32), attribute uint16

/// Merges bit-identical vertices so shared edges share indices.
class VertexMerger {
 public:
  std::uint32_t index_of(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d>& vertices) {
    // Adding +0.0 turns −0.0 into +0.0, so the two zeros merge.
    const Key key{std::bit_cast<std::uint64_t>(p.x() + 0.0), std::bit_cast<std::uint64_t>(p.y() + 0.0),
                  std::bit_cast<std::uint64_t>(p.z() + 0.0)};
    const auto [it, inserted] = index_.try_emplace(key, static_cast<std::uint32_t>(vertices.size()));
    if (inserted) vertices.push_back(p);
    return it->second;
  }

 private:
  using Key = std::array<std::uint64_t, 3>;
  struct KeyHash {
    std::size_t operator()(const Key& k) const {
      std::uint64_t h = 0x9e3779b97f4a7c15ULL;
      for (const auto part : k) h = (h ^ part) * 0x100000001b3ULL + (h >> 29);
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<Key, std::uint32_t, KeyHash> index_;
};

std::uint32_t read_u32_le(const char* p) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(p[i]);
  return v;
}

float read_f32_le(const char* p) { return std::bit_cast<float>(read_u32_le(p)); }

ParsedMesh finish(geometry::TriangleMesh mesh, const ImportOptions& options) {
  mesh.material_ids.assign(mesh.triangles.size(), 0);
  apply_import_options(mesh, options);
  return ParsedMesh{std::move(mesh), {"default"}};
}

ParseResult parse_binary(std::string_view bytes, std::uint32_t count, const ImportOptions& options,
                         const ParseLimits& limits) {
  if (count > limits.max_triangles) {
    return ParseError{fmt::format("binary STL: header declares {} triangles, more than the limit of {}",
                                  count, limits.max_triangles)};
  }
  geometry::TriangleMesh mesh;
  mesh.triangles.reserve(count);  // the caller has checked the size against count
  VertexMerger merger;
  for (std::uint32_t t = 0; t < count; ++t) {
    const std::size_t record = kHeaderBytes + kCountBytes + std::size_t{t} * kRecordBytes;
    geometry::TriangleIndices tri{};
    for (int corner = 0; corner < 3; ++corner) {
      const std::size_t at = record + 12 + 12 * static_cast<std::size_t>(corner);
      Eigen::Vector3d p;
      for (int axis = 0; axis < 3; ++axis) {
        p[axis] = read_f32_le(bytes.data() + at + 4 * static_cast<std::size_t>(axis));
      }
      if (!p.allFinite()) {
        return ParseError{fmt::format("binary STL: triangle {} (byte offset {}): vertex {} has a coordinate "
                                      "that is not a finite number",
                                      t, at, corner)};
      }
      tri[static_cast<std::size_t>(corner)] = merger.index_of(p, mesh.vertices);
    }
    mesh.triangles.push_back(tri);
  }
  return finish(std::move(mesh), options);
}

/// Whitespace tokens of an ASCII STL, with the line each starts on.
class Tokenizer {
 public:
  explicit Tokenizer(std::string_view text) : text_(text) {}

  std::optional<std::string_view> next() {
    skip_space();
    if (pos_ >= text_.size()) return std::nullopt;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    token_line_ = line_;
    return text_.substr(start, pos_ - start);
  }

  /// Skips the rest of the current line (solid and endsolid names).
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
  }

  std::size_t line() const { return token_line_; }

 private:
  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\f' || c == '\v'; }
  void skip_space() {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }

  std::string_view text_;
  std::size_t pos_ = 0;
  std::size_t line_ = 1;
  std::size_t token_line_ = 1;
};

std::optional<double> to_double(std::string_view token) {
  if (!token.empty() && token.front() == '+') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (ec != std::errc{} || end != token.data() + token.size()) return std::nullopt;
  return value;
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const auto lower = [](char c) { return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c; };
    if (lower(a[i]) != lower(b[i])) return false;
  }
  return true;
}

ParseResult parse_ascii(std::string_view text, const ImportOptions& options, const ParseLimits& limits) {
  Tokenizer tokens(text);
  geometry::TriangleMesh mesh;
  VertexMerger merger;

  const auto error = [&](std::string_view what) {
    return ParseError{fmt::format("ASCII STL line {}: {}", tokens.line(), what)};
  };
  // Expects the keyword `word`; an ASCII STL's keywords are lower case, but
  // some exporters shout, so case is ignored.
  const auto expect = [&](std::string_view word) -> std::optional<ParseError> {
    const auto token = tokens.next();
    if (!token) return ParseError{fmt::format("ASCII STL: file ends where '{}' was expected", word)};
    if (!equals_ignoring_case(*token, word)) {
      return error(fmt::format("expected '{}' but found '{}'", word, *token));
    }
    return std::nullopt;
  };

  bool any_solid = false;
  while (true) {
    const auto token = tokens.next();
    if (!token) break;
    if (!equals_ignoring_case(*token, "solid")) {
      return error(fmt::format("expected 'solid' but found '{}'", *token));
    }
    any_solid = true;
    tokens.skip_line();  // the solid's name
    while (true) {
      const auto keyword = tokens.next();
      if (!keyword) return ParseError{"ASCII STL: file ends inside a solid (missing 'endsolid')"};
      if (equals_ignoring_case(*keyword, "endsolid")) {
        tokens.skip_line();
        break;
      }
      if (!equals_ignoring_case(*keyword, "facet")) {
        return error(fmt::format("expected 'facet' or 'endsolid' but found '{}'", *keyword));
      }
      if (auto e = expect("normal")) return *e;
      for (int i = 0; i < 3; ++i) {
        // Normals are ignored, but must be numbers; some exporters write NaN
        // for degenerate facets, which is harmless here.
        const auto n = tokens.next();
        if (!n || !to_double(*n)) return error("facet normal needs three numbers");
      }
      if (auto e = expect("outer")) return *e;
      if (auto e = expect("loop")) return *e;
      if (mesh.triangles.size() >= limits.max_triangles) {
        return error(fmt::format("more than the limit of {} triangles", limits.max_triangles));
      }
      geometry::TriangleIndices tri{};
      for (std::size_t corner = 0; corner < 3; ++corner) {
        if (auto e = expect("vertex")) return *e;
        Eigen::Vector3d p;
        for (int axis = 0; axis < 3; ++axis) {
          const auto token_value = tokens.next();
          if (!token_value) return ParseError{"ASCII STL: file ends inside a vertex"};
          const auto value = to_double(*token_value);
          if (!value) return error(fmt::format("vertex coordinate '{}' is not a number", *token_value));
          if (!std::isfinite(*value)) {
            return error(fmt::format("vertex coordinate '{}' is not finite", *token_value));
          }
          p[axis] = *value;
        }
        tri[corner] = merger.index_of(p, mesh.vertices);
      }
      if (auto e = expect("endloop")) return *e;
      if (auto e = expect("endfacet")) return *e;
      mesh.triangles.push_back(tri);
    }
  }
  if (!any_solid) return ParseError{"ASCII STL: empty file"};
  return finish(std::move(mesh), options);
}

bool starts_with_solid(std::string_view bytes) {
  std::size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\r' || bytes[i] == '\n')) ++i;
  return bytes.size() - i >= 5 && equals_ignoring_case(bytes.substr(i, 5), "solid");
}

}  // namespace

ParseResult parse_stl(std::string_view bytes, const ImportOptions& options, const ParseLimits& limits) {
  if (bytes.size() >= kHeaderBytes + kCountBytes) {
    const std::uint32_t count = read_u32_le(bytes.data() + kHeaderBytes);
    const std::uint64_t expected = kHeaderBytes + kCountBytes + std::uint64_t{count} * kRecordBytes;
    if (expected == bytes.size()) return parse_binary(bytes, count, options, limits);
    if (!starts_with_solid(bytes)) {
      return ParseError{fmt::format("binary STL: header declares {} triangles, which needs {} bytes, but the "
                                    "file has {} bytes (truncated or not an STL file)",
                                    count, expected, bytes.size())};
    }
  } else if (!starts_with_solid(bytes)) {
    return ParseError{fmt::format("STL: {} bytes is too short for a binary STL (84 bytes of header and count) "
                                  "and the file does not begin with 'solid'",
                                  bytes.size())};
  }
  return parse_ascii(bytes, options, limits);
}

}  // namespace tachy::mesh_io
