// SPDX-License-Identifier: Apache-2.0
#include "tachy/mesh_io/ply.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <bit>
#include <charconv>
#include <cmath>
#include <optional>
#include <string>

namespace tachy::mesh_io {
namespace {

/// Longest list (a face's vertex count) accepted: far above any real
/// polygon, and small enough to convert exactly.
constexpr double kMaxListLength = 1 << 20;

enum class Encoding { ascii, little_endian, big_endian };

enum class Type { int8, uint8, int16, uint16, int32, uint32, float32, float64 };

std::optional<Type> type_from_name(std::string_view name) {
  if (name == "char" || name == "int8") return Type::int8;
  if (name == "uchar" || name == "uint8") return Type::uint8;
  if (name == "short" || name == "int16") return Type::int16;
  if (name == "ushort" || name == "uint16") return Type::uint16;
  if (name == "int" || name == "int32") return Type::int32;
  if (name == "uint" || name == "uint32") return Type::uint32;
  if (name == "float" || name == "float32") return Type::float32;
  if (name == "double" || name == "float64") return Type::float64;
  return std::nullopt;
}

std::size_t size_of(Type type) {
  switch (type) {
    case Type::int8:
    case Type::uint8: return 1;
    case Type::int16:
    case Type::uint16: return 2;
    case Type::int32:
    case Type::uint32:
    case Type::float32: return 4;
    case Type::float64: return 8;
  }
  return 1;
}

bool is_integer(Type type) { return type != Type::float32 && type != Type::float64; }

struct Property {
  std::string name;
  Type type = Type::float32;
  bool is_list = false;
  Type count_type = Type::uint8;  // for lists
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  Encoding encoding = Encoding::ascii;
  std::vector<Element> elements;
  std::size_t data_offset = 0;  // first byte after "end_header\n"
  std::size_t data_line = 0;    // file line number of the first data line (ascii)
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::variant<Header, ParseError> parse_header(std::string_view bytes) {
  Header header;
  std::size_t pos = 0;
  std::size_t line_number = 0;
  bool have_format = false;
  constexpr std::size_t kMaxHeaderBytes = 1 << 16;  // real headers are a few hundred bytes
  while (true) {
    if (pos >= bytes.size()) return ParseError{"PLY: file ends inside the header (no 'end_header')"};
    if (pos > kMaxHeaderBytes) return ParseError{fmt::format("PLY: header longer than {} bytes", kMaxHeaderBytes)};
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) return ParseError{"PLY: file ends inside the header (no 'end_header')"};
    std::string_view line = bytes.substr(pos, eol - pos);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = eol + 1;
    ++line_number;
    const auto error = [&](std::string_view what) {
      return ParseError{fmt::format("PLY header line {}: {}", line_number, what)};
    };
    const auto words = split_words(line);
    if (line_number == 1) {
      if (words.size() != 1 || words[0] != "ply") return error("a PLY file must begin with the line 'ply'");
      continue;
    }
    if (words.empty() || words[0] == "comment" || words[0] == "obj_info") continue;
    if (words[0] == "format") {
      if (words.size() != 3) return error("expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
      if (words[1] == "ascii") {
        header.encoding = Encoding::ascii;
      } else if (words[1] == "binary_little_endian") {
        header.encoding = Encoding::little_endian;
      } else if (words[1] == "binary_big_endian") {
        header.encoding = Encoding::big_endian;
      } else {
        return error(fmt::format("unknown format '{}'", words[1]));
      }
      if (words[2] != "1.0") return error(fmt::format("unsupported PLY version '{}'", words[2]));
      have_format = true;
    } else if (words[0] == "element") {
      if (words.size() != 3) return error("expected 'element <name> <count>'");
      Element element;
      element.name = std::string(words[1]);
      const auto [end, ec] = std::from_chars(words[2].data(), words[2].data() + words[2].size(), element.count);
      if (ec != std::errc{} || end != words[2].data() + words[2].size()) {
        return error(fmt::format("element count '{}' is not a non-negative integer", words[2]));
      }
      header.elements.push_back(std::move(element));
    } else if (words[0] == "property") {
      if (header.elements.empty()) return error("property before any element");
      Property property;
      if (words.size() == 5 && words[1] == "list") {
        const auto count_type = type_from_name(words[2]);
        const auto item_type = type_from_name(words[3]);
        if (!count_type || !item_type) return error("unknown type in list property");
        if (!is_integer(*count_type)) return error("a list's count type must be an integer type");
        property = Property{std::string(words[4]), *item_type, true, *count_type};
      } else if (words.size() == 3) {
        const auto type = type_from_name(words[1]);
        if (!type) return error(fmt::format("unknown property type '{}'", words[1]));
        property = Property{std::string(words[2]), *type, false, Type::uint8};
      } else {
        return error("expected 'property <type> <name>' or 'property list <count type> <type> <name>'");
      }
      header.elements.back().properties.push_back(std::move(property));
    } else if (words[0] == "end_header") {
      if (!have_format) return error("'end_header' before any 'format' line");
      header.data_offset = pos;
      header.data_line = line_number + 1;
      return header;
    } else {
      return error(fmt::format("unknown header keyword '{}'", words[0]));
    }
  }
}

/// Reads property values one by one from the data section, in either encoding.
/// Errors carry the file line (ascii) or byte offset (binary).
class DataReader {
 public:
  DataReader(std::string_view bytes, const Header& header)
      : bytes_(bytes), encoding_(header.encoding), pos_(header.data_offset), line_(header.data_line) {}

  /// Next value as double; nullopt on truncation or a malformed token, with
  /// error() describing it.
  std::optional<double> read(Type type) {
    last_pos_ = pos_;
    last_line_ = line_;
    return encoding_ == Encoding::ascii ? read_ascii(type) : read_binary(type);
  }

  /// Where the last value read starts.
  std::string where() const {
    return encoding_ == Encoding::ascii ? fmt::format("line {}", last_line_)
                                        : fmt::format("byte offset {}", last_pos_);
  }
  const std::string& error() const { return error_; }
  std::size_t remaining_bytes() const { return bytes_.size() - pos_; }
  /// Smallest number of bytes one value of `type` can take in this encoding.
  std::size_t min_value_bytes(Type type) const { return encoding_ == Encoding::ascii ? 2 : size_of(type); }

 private:
  std::optional<double> read_binary(Type type) {
    const std::size_t n = size_of(type);
    if (bytes_.size() - pos_ < n) {
      error_ = fmt::format("file truncated at byte offset {} (needs {} more bytes)", pos_, n);
      return std::nullopt;
    }
    std::uint64_t raw = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto byte = static_cast<unsigned char>(bytes_[pos_ + (encoding_ == Encoding::little_endian ? n - 1 - i : i)]);
      raw = (raw << 8) | byte;
    }
    pos_ += n;
    switch (type) {
      case Type::int8: return static_cast<double>(static_cast<std::int8_t>(raw));
      case Type::uint8: return static_cast<double>(static_cast<std::uint8_t>(raw));
      case Type::int16: return static_cast<double>(static_cast<std::int16_t>(raw));
      case Type::uint16: return static_cast<double>(static_cast<std::uint16_t>(raw));
      case Type::int32: return static_cast<double>(static_cast<std::int32_t>(raw));
      case Type::uint32: return static_cast<double>(static_cast<std::uint32_t>(raw));
      case Type::float32: return static_cast<double>(std::bit_cast<float>(static_cast<std::uint32_t>(raw)));
      case Type::float64: return std::bit_cast<double>(raw);
    }
    return std::nullopt;
  }

  std::optional<double> read_ascii(Type type) {
    while (pos_ < bytes_.size() && is_space(bytes_[pos_])) {
      if (bytes_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= bytes_.size()) {
      error_ = fmt::format("file ends at line {} where a value was expected", line_);
      return std::nullopt;
    }
    const std::size_t start = pos_;
    last_line_ = line_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_])) ++pos_;
    std::string_view token = bytes_.substr(start, pos_ - start);
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
    if (ec != std::errc{} || end != token.data() + token.size()) {
      error_ = fmt::format("line {}: '{}' is not a number", line_, bytes_.substr(start, pos_ - start));
      return std::nullopt;
    }
    if (is_integer(type) && value != std::floor(value)) {
      error_ = fmt::format("line {}: '{}' is not an integer", line_, token);
      return std::nullopt;
    }
    return value;
  }

  static bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }

  std::string_view bytes_;
  Encoding encoding_;
  std::size_t pos_;
  std::size_t line_;
  std::size_t last_pos_ = 0;
  std::size_t last_line_ = 0;
  std::string error_;
};

/// Minimum bytes one instance of `element` occupies, to bound its declared count
/// by the data actually present before anything is reserved.
std::size_t min_instance_bytes(const Element& element, const DataReader& reader) {
  std::size_t n = 0;
  for (const auto& p : element.properties) n += reader.min_value_bytes(p.is_list ? p.count_type : p.type);
  return n;
}

}  // namespace

ParseResult parse_ply(std::string_view bytes, const ImportOptions& options, const ParseLimits& limits) {
  auto parsed_header = parse_header(bytes);
  if (auto* e = std::get_if<ParseError>(&parsed_header)) return *e;
  const Header& header = std::get<Header>(parsed_header);

  const Element* vertex_element = nullptr;
  for (const auto& element : header.elements) {
    if (element.name == "vertex") vertex_element = &element;
  }
  if (vertex_element == nullptr) return ParseError{"PLY: no 'element vertex' in the header"};
  if (vertex_element->count > limits.max_vertices) {
    return ParseError{fmt::format("PLY: {} vertices declared, more than the limit of {}", vertex_element->count,
                                  limits.max_vertices)};
  }
  std::array<int, 3> xyz_property{-1, -1, -1};
  for (std::size_t i = 0; i < vertex_element->properties.size(); ++i) {
    const auto& p = vertex_element->properties[i];
    for (int axis = 0; axis < 3; ++axis) {
      if (!p.is_list && p.name == std::string_view("xyz").substr(static_cast<std::size_t>(axis), 1)) {
        xyz_property[static_cast<std::size_t>(axis)] = static_cast<int>(i);
      }
    }
  }
  if (std::find(xyz_property.begin(), xyz_property.end(), -1) != xyz_property.end()) {
    return ParseError{"PLY: 'element vertex' needs scalar properties x, y and z"};
  }

  DataReader reader(bytes, header);
  geometry::TriangleMesh mesh;
  for (const auto& element : header.elements) {
    if (element.properties.empty()) continue;  // nothing to read, whatever its count
    const std::size_t min_bytes = min_instance_bytes(element, reader);
    if (min_bytes > 0 && element.count > reader.remaining_bytes() / min_bytes + 1) {
      return ParseError{fmt::format("PLY: element '{}' declares {} instances, more than the {} bytes of data "
                                    "left can hold (truncated file?)",
                                    element.name, element.count, reader.remaining_bytes())};
    }
    const bool is_vertex = &element == vertex_element;
    const bool is_face = element.name == "face";
    int index_property = -1;
    if (is_face) {
      for (std::size_t i = 0; i < element.properties.size(); ++i) {
        const auto& p = element.properties[i];
        if (p.is_list && (p.name == "vertex_indices" || p.name == "vertex_index")) {
          index_property = static_cast<int>(i);
        }
      }
      if (index_property < 0) return ParseError{"PLY: 'element face' has no list property 'vertex_indices'"};
      if (!is_integer(element.properties[static_cast<std::size_t>(index_property)].type)) {
        return ParseError{"PLY: face vertex indices must have an integer type"};
      }
    }
    if (is_vertex) mesh.vertices.reserve(element.count);
    for (std::uint64_t instance = 0; instance < element.count; ++instance) {
      Eigen::Vector3d p = Eigen::Vector3d::Zero();
      for (std::size_t pi = 0; pi < element.properties.size(); ++pi) {
        const Property& property = element.properties[pi];
        if (!property.is_list) {
          const auto value = reader.read(property.type);
          if (!value) return ParseError{fmt::format("PLY: element '{}' {}: {}", element.name, instance, reader.error())};
          const std::string where = reader.where();
          if (is_vertex) {
            for (int axis = 0; axis < 3; ++axis) {
              if (xyz_property[static_cast<std::size_t>(axis)] == static_cast<int>(pi)) {
                if (!std::isfinite(*value)) {
                  return ParseError{fmt::format("PLY: vertex {} ({}): coordinate {} is not finite", instance, where,
                                                "xyz"[axis])};
                }
                p[axis] = *value;
              }
            }
          }
          continue;
        }
        const auto count_value = reader.read(property.count_type);
        if (!count_value) return ParseError{fmt::format("PLY: element '{}' {}: {}", element.name, instance, reader.error())};
        const std::string where = reader.where();
        // The count type may be a float in a hostile file: anything but a whole
        // number in range would be undefined behaviour to convert.
        if (!(*count_value >= 0) || *count_value > kMaxListLength || *count_value != std::floor(*count_value)) {
          return ParseError{fmt::format("PLY: element '{}' {} ({}): list length {} is not a whole number in [0, {}]",
                                        element.name, instance, where, *count_value, kMaxListLength)};
        }
        const auto length = static_cast<std::uint64_t>(*count_value);
        const bool is_indices = is_face && static_cast<int>(pi) == index_property;
        if (is_indices && length < 3) {
          return ParseError{fmt::format("PLY: face {} ({}): a face needs at least 3 vertices, this one has {}",
                                        instance, where, length)};
        }
        std::uint32_t first = 0;
        std::uint32_t previous = 0;
        for (std::uint64_t k = 0; k < length; ++k) {
          const auto value = reader.read(property.type);
          if (!value) return ParseError{fmt::format("PLY: element '{}' {}: {}", element.name, instance, reader.error())};
          if (!is_indices) continue;
          if (!std::isfinite(*value) || *value < 0 || *value >= static_cast<double>(vertex_element->count) ||
              *value != std::floor(*value)) {
            return ParseError{fmt::format("PLY: face {} ({}): vertex index {} out of range ({} vertices)", instance,
                                          where, *value, vertex_element->count)};
          }
          const auto index = static_cast<std::uint32_t>(*value);
          if (k == 0) {
            first = index;
          } else if (k >= 2) {
            if (mesh.triangles.size() >= limits.max_triangles) {
              return ParseError{fmt::format("PLY: face {} ({}): more than the limit of {} triangles", instance,
                                            where, limits.max_triangles)};
            }
            mesh.triangles.push_back({first, previous, index});
          }
          previous = index;
        }
      }
      if (is_vertex) mesh.vertices.push_back(p);
    }
  }
  mesh.material_ids.assign(mesh.triangles.size(), 0);
  apply_import_options(mesh, options);
  return ParsedMesh{std::move(mesh), {"default"}};
}

}  // namespace tachy::mesh_io
