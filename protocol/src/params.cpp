// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace tachy::protocol {

using nlohmann::json;

struct ParamReader::State {
  struct Scope {
    const json* object = nullptr;  ///< null when the value was not an object (already reported)
    std::string path;              ///< "params", "params.pose", "params.points[3]"
    std::vector<std::string> seen;
  };
  struct Issue {
    std::string field;
    std::string reason;
  };
  std::vector<Scope> scopes;
  std::vector<Issue> issues;  ///< the first kMaxReportedIssues
  std::size_t issue_count = 0;
  bool unknown_checked = false;
};

namespace {

/// Issues named in the message itself; the rest are only counted there.
constexpr std::size_t kIssuesInMessage = 3;
/// Unknown keys come from the client and may be long.
constexpr std::size_t kMaxKeyBytes = 64;

std::string quote(std::string_view text) {
  return json(truncate_utf8(text, kMaxKeyBytes)).dump(-1, ' ', false, json::error_handler_t::replace);
}

/// Either the value or why not.
template <class T>
struct Read {
  std::optional<T> value;
  std::string reason;
};

Read<double> read_number(const json& value) {
  if (!value.is_number()) return {std::nullopt, fmt::format("expected a finite number, got {}", value.type_name())};
  const double number = value.get<double>();
  // The parser refuses overflowing literals, but json built in code can hold
  // inf or NaN, and a non-finite value must never reach the instrument.
  if (!std::isfinite(number)) return {std::nullopt, fmt::format("expected a finite number, got {}", number)};
  return {number, {}};
}

Read<double> read_number_in(const json& value, double min, double max) {
  Read<double> read = read_number(value);
  if (read.value && !(*read.value >= min && *read.value <= max)) {
    return {std::nullopt, fmt::format("must be between {} and {}, got {}", min, max, *read.value)};
  }
  return read;
}

Read<std::int64_t> read_integer(const json& value, std::int64_t min, std::int64_t max) {
  const auto out_of_range = [&](const auto& got) {
    return Read<std::int64_t>{std::nullopt, fmt::format("must be between {} and {}, got {}", min, max, got)};
  };
  if (value.is_number_unsigned()) {
    const auto u = value.get<std::uint64_t>();
    if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) return out_of_range(u);
    const auto i = static_cast<std::int64_t>(u);
    if (i < min || i > max) return out_of_range(i);
    return {i, {}};
  }
  if (value.is_number_integer()) {
    const auto i = value.get<std::int64_t>();
    if (i < min || i > max) return out_of_range(i);
    return {i, {}};
  }
  if (value.is_number_float()) {
    const double d = value.get<double>();
    if (!std::isfinite(d) || d != std::trunc(d)) return {std::nullopt, fmt::format("expected an integer, got {}", d)};
    // 2^63 is exactly representable; [−2^63, 2^63) converts without UB.
    constexpr double kTwo63 = 9223372036854775808.0;
    if (d < -kTwo63 || d >= kTwo63) return out_of_range(d);
    const auto i = static_cast<std::int64_t>(d);
    if (i < min || i > max) return out_of_range(d);
    return {i, {}};
  }
  return {std::nullopt, fmt::format("expected an integer, got {}", value.type_name())};
}

Read<bool> read_boolean(const json& value) {
  if (!value.is_boolean()) return {std::nullopt, fmt::format("expected a boolean, got {}", value.type_name())};
  return {value.get<bool>(), {}};
}

Read<std::string> read_string(const json& value) {
  if (!value.is_string()) return {std::nullopt, fmt::format("expected a string, got {}", value.type_name())};
  return {value.get<std::string>(), {}};
}

Read<std::string> read_enumeration(const json& value, std::span<const std::string_view> allowed) {
  Read<std::string> read = read_string(value);
  if (!read.value) return read;
  if (std::find(allowed.begin(), allowed.end(), *read.value) != allowed.end()) return read;
  std::string choices;
  for (const std::string_view choice : allowed) {
    if (!choices.empty()) choices += ", ";
    choices += quote(choice);
  }
  return {std::nullopt, fmt::format("must be one of {}, got {}", choices, quote(*read.value))};
}

}  // namespace

ParamReader::ParamReader(const json& params) : state_(std::make_shared<State>()) {
  // Absent params read as an empty object, so required ones are reported missing.
  static const json kNoParams = json::object();
  if (params.is_null()) {
    add_scope(&kNoParams, "params");
  } else if (params.is_object()) {
    add_scope(&params, "params");
  } else {
    add_scope(nullptr, "params");
    state_->issue_count = 1;
    state_->issues.push_back(
        {"params", fmt::format("expected named parameters (an object), got {}", params.type_name())});
  }
}

ParamReader::ParamReader(std::shared_ptr<State> state, std::size_t scope) : state_(std::move(state)), scope_(scope) {}

std::size_t ParamReader::add_scope(const json* object, std::string scope_path) {
  state_->scopes.push_back({object, std::move(scope_path), {}});
  return state_->scopes.size() - 1;
}

std::string ParamReader::path(std::string_view name) const {
  return fmt::format("{}.{}", state_->scopes[scope_].path, name);
}

void ParamReader::fail(std::string_view name, std::string reason) {
  ++state_->issue_count;
  if (state_->issues.size() < kMaxReportedIssues) state_->issues.push_back({path(name), std::move(reason)});
}

const json* ParamReader::lookup(std::string_view name, bool required) {
  State::Scope& scope = state_->scopes[scope_];
  if (scope.object == nullptr) return nullptr;  // the container itself was wrong; reported once
  scope.seen.emplace_back(name);
  const auto it = scope.object->find(name);
  if (it == scope.object->end() || (!required && it->is_null())) {
    if (required) fail(name, "missing required parameter");
    return nullptr;
  }
  return &*it;
}

template <class T, class Convert>
std::optional<T> ParamReader::read(std::string_view name, bool required, Convert convert) {
  const json* value = lookup(name, required);
  if (value == nullptr) return std::nullopt;
  Read<T> result = convert(*value);
  if (!result.value) fail(name, std::move(result.reason));
  return std::move(result.value);
}

double ParamReader::number(std::string_view name) { return read<double>(name, true, read_number).value_or(0.0); }

std::optional<double> ParamReader::optional_number(std::string_view name) {
  return read<double>(name, false, read_number);
}

double ParamReader::number_in(std::string_view name, double min, double max) {
  return read<double>(name, true, [&](const json& v) { return read_number_in(v, min, max); }).value_or(0.0);
}

std::optional<double> ParamReader::optional_number_in(std::string_view name, double min, double max) {
  return read<double>(name, false, [&](const json& v) { return read_number_in(v, min, max); });
}

std::int64_t ParamReader::integer(std::string_view name, std::int64_t min, std::int64_t max) {
  return read<std::int64_t>(name, true, [&](const json& v) { return read_integer(v, min, max); }).value_or(0);
}

std::optional<std::int64_t> ParamReader::optional_integer(std::string_view name, std::int64_t min,
                                                          std::int64_t max) {
  return read<std::int64_t>(name, false, [&](const json& v) { return read_integer(v, min, max); });
}

bool ParamReader::boolean(std::string_view name) { return read<bool>(name, true, read_boolean).value_or(false); }

std::optional<bool> ParamReader::optional_boolean(std::string_view name) {
  return read<bool>(name, false, read_boolean);
}

std::string ParamReader::string(std::string_view name) {
  return read<std::string>(name, true, read_string).value_or(std::string{});
}

std::optional<std::string> ParamReader::optional_string(std::string_view name) {
  return read<std::string>(name, false, read_string);
}

std::string ParamReader::enumeration(std::string_view name, std::span<const std::string_view> allowed) {
  return read<std::string>(name, true, [&](const json& v) { return read_enumeration(v, allowed); })
      .value_or(std::string{});
}

std::optional<std::string> ParamReader::optional_enumeration(std::string_view name,
                                                             std::span<const std::string_view> allowed) {
  return read<std::string>(name, false, [&](const json& v) { return read_enumeration(v, allowed); });
}

std::optional<std::size_t> ParamReader::array_size(const json& value, std::string_view name, std::string_view what,
                                                   std::size_t min_count, std::size_t max_count) {
  if (!value.is_array()) {
    fail(name, fmt::format("expected an array of {}, got {}", what, value.type_name()));
    return std::nullopt;
  }
  if (value.size() < min_count || value.size() > max_count) {
    fail(name, fmt::format("must have between {} and {} elements, got {}", min_count, max_count, value.size()));
    return std::nullopt;
  }
  return value.size();
}

std::vector<double> ParamReader::number_array(std::string_view name, std::size_t min_count, std::size_t max_count) {
  const json* value = lookup(name, true);
  if (value == nullptr) return {};
  return numbers_of(*value, name, min_count, max_count);
}

std::optional<std::vector<double>> ParamReader::optional_number_array(std::string_view name, std::size_t min_count,
                                                                      std::size_t max_count) {
  const json* value = lookup(name, false);
  if (value == nullptr) return std::nullopt;
  return numbers_of(*value, name, min_count, max_count);
}

std::vector<double> ParamReader::numbers_of(const json& value, std::string_view name, std::size_t min_count,
                                            std::size_t max_count) {
  if (!array_size(value, name, "numbers", min_count, max_count)) return {};
  std::vector<double> numbers;
  numbers.reserve(value.size());
  for (std::size_t i = 0; i < value.size(); ++i) {
    Read<double> element = read_number(value[i]);
    if (!element.value) {
      fail(fmt::format("{}[{}]", name, i), std::move(element.reason));
      return {};
    }
    numbers.push_back(*element.value);
  }
  return numbers;
}

ParamReader ParamReader::object(std::string_view name) {
  const json* value = lookup(name, true);
  if (value != nullptr && !value->is_object()) {
    fail(name, fmt::format("expected an object, got {}", value->type_name()));
    value = nullptr;
  }
  // A missing or wrong object still yields a reader, one that reads nothing,
  // so the handler can go on without checks; the failure is already recorded.
  return ParamReader{state_, add_scope(value, path(name))};
}

std::optional<ParamReader> ParamReader::optional_object(std::string_view name) {
  const json* value = lookup(name, false);
  if (value == nullptr) return std::nullopt;
  if (!value->is_object()) {
    fail(name, fmt::format("expected an object, got {}", value->type_name()));
    return ParamReader{state_, add_scope(nullptr, path(name))};
  }
  return ParamReader{state_, add_scope(value, path(name))};
}

std::vector<ParamReader> ParamReader::read_object_array(const json& value, std::string_view name,
                                                        std::size_t min_count, std::size_t max_count) {
  if (!array_size(value, name, "objects", min_count, max_count)) return {};
  std::vector<ParamReader> readers;
  readers.reserve(value.size());
  const std::string base = path(name);
  for (std::size_t i = 0; i < value.size(); ++i) {
    const json& element = value[i];
    const std::string element_name = fmt::format("{}[{}]", name, i);
    if (!element.is_object()) fail(element_name, fmt::format("expected an object, got {}", element.type_name()));
    readers.push_back(
        ParamReader{state_, add_scope(element.is_object() ? &element : nullptr, fmt::format("{}[{}]", base, i))});
  }
  return readers;
}

std::vector<ParamReader> ParamReader::object_array(std::string_view name, std::size_t min_count,
                                                   std::size_t max_count) {
  const json* value = lookup(name, true);
  if (value == nullptr) return {};
  return read_object_array(*value, name, min_count, max_count);
}

std::optional<std::vector<ParamReader>> ParamReader::optional_object_array(std::string_view name,
                                                                           std::size_t min_count,
                                                                           std::size_t max_count) {
  const json* value = lookup(name, false);
  if (value == nullptr) return std::nullopt;
  return read_object_array(*value, name, min_count, max_count);
}

std::optional<RpcFailure> ParamReader::finish() {
  State& state = *state_;
  if (!state.unknown_checked) {
    state.unknown_checked = true;
    for (const State::Scope& scope : state.scopes) {
      if (scope.object == nullptr) continue;
      for (const auto& [key, unused] : scope.object->items()) {
        if (std::find(scope.seen.begin(), scope.seen.end(), key) != scope.seen.end()) continue;
        ++state.issue_count;
        if (state.issues.size() < kMaxReportedIssues) {
          // The key is the client's text: quoted when it is not a plain name.
          const bool plain = !key.empty() && key.size() <= kMaxKeyBytes &&
                             std::all_of(key.begin(), key.end(), [](char c) {
                               return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                                      c == '_' || c == '-';
                             });
          state.issues.push_back({fmt::format("{}.{}", scope.path, plain ? key : quote(key)), "unknown parameter"});
        }
      }
    }
  }
  if (state.issue_count == 0) return std::nullopt;

  std::string message;
  json errors = json::array();
  for (std::size_t i = 0; i < state.issues.size(); ++i) {
    const State::Issue& issue = state.issues[i];
    if (i < kIssuesInMessage) {
      if (!message.empty()) message += "; ";
      message += fmt::format("{}: {}", issue.field, issue.reason);
    }
    errors.push_back(json{{"field", issue.field}, {"reason", issue.reason}});
  }
  if (state.issue_count > kIssuesInMessage) {
    message += fmt::format("; and {} more", state.issue_count - kIssuesInMessage);
  }
  return RpcFailure::rpc(RpcError::invalid_params, std::move(message), json{{"errors", std::move(errors)}});
}

RpcFailure invalid_param(std::string_view field, std::string_view reason) {
  const std::string path = fmt::format("params.{}", field);
  return RpcFailure::rpc(RpcError::invalid_params, fmt::format("{}: {}", path, reason),
                         json{{"errors", json::array({json{{"field", path}, {"reason", reason}}})}});
}

}  // namespace tachy::protocol
