// SPDX-License-Identifier: Apache-2.0
// Builds the document of one request line from nlohmann's SAX events and
// notes the first member name that occurs twice in one object.
//
// Why not json::parse with a parser callback: the callback parser runs a
// std::function per token and the duplicate check needed a set of names per
// object; replacing both (with the response written as text) took tachyd from
// 39.9k to 28.7k instructions per system.ping (callgrind, 64 clients). Here
// the object being built is its own set: a name is a duplicate exactly when
// the object already holds it.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace tachy::protocol::detail {

class JsonDomBuilder {
 public:
  using json = nlohmann::json;

  explicit JsonDomBuilder(json& root) : root_(root) {}

  bool null() { return place(nullptr) != nullptr; }
  bool boolean(bool value) { return place(value) != nullptr; }
  bool number_integer(json::number_integer_t value) { return place(value) != nullptr; }
  bool number_unsigned(json::number_unsigned_t value) { return place(value) != nullptr; }
  bool number_float(json::number_float_t value, const json::string_t& /*literal*/) {
    return place(value) != nullptr;
  }
  bool string(json::string_t& value) { return place(std::move(value)) != nullptr; }
  bool binary(json::binary_t& value) { return place(json::binary(std::move(value))) != nullptr; }

  bool start_object(std::size_t /*elements: unknown while parsing text*/) {
    open_.push_back(place(json::value_t::object));
    return true;
  }
  bool key(json::string_t& name) {
    auto& members = open_.back()->get_ref<json::object_t&>();
    // try_emplace leaves `name` alone when the member exists.
    auto [member, inserted] = members.try_emplace(std::move(name));
    if (!inserted && !first_duplicate_) first_duplicate_ = member->first;
    member_ = &member->second;  // a repeated name's value replaces the first, as json::parse does
    return true;
  }
  bool end_object() {
    open_.pop_back();
    return true;
  }
  bool start_array(std::size_t /*elements*/) {
    open_.push_back(place(json::value_t::array));
    return true;
  }
  bool end_array() {
    open_.pop_back();
    return true;
  }

  /// Syntax errors and number overflow (parse_error.1xx, out_of_range.406):
  /// kept, and the parse stops.
  bool parse_error(std::size_t /*position*/, const std::string& /*last_token*/, const json::exception& error) {
    error_what_ = error.what();
    return false;
  }

  /// what() of the exception json::parse would have thrown; empty after a good parse.
  const std::string& error_what() const { return error_what_; }
  const std::optional<std::string>& first_duplicate() const { return first_duplicate_; }

 private:
  // Puts a value where the parser is: the root, the next element of the
  // innermost open array, or the member whose name came last. Pointers in
  // open_ stay valid: an open container is always the last thing added to its
  // parent, and nothing is added to the parent until it closes.
  json* place(json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *open_.back();
    if (parent.is_array()) {
      auto& elements = parent.get_ref<json::array_t&>();
      elements.push_back(std::move(value));
      return &elements.back();
    }
    *member_ = std::move(value);
    return member_;
  }

  json& root_;
  std::vector<json*> open_;  ///< objects and arrays being filled, innermost last
  json* member_ = nullptr;   ///< the value slot of the last key in the innermost object
  std::optional<std::string> first_duplicate_;
  std::string error_what_;
};

}  // namespace tachy::protocol::detail
