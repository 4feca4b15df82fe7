// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/method_registry.hpp"

#include <fmt/format.h>

namespace tachy::protocol {
namespace {

bool is_segment_start(char c) { return c >= 'a' && c <= 'z'; }
bool is_segment_char(char c) { return is_segment_start(c) || (c >= '0' && c <= '9') || c == '_'; }

/// Method names come from the client and may be anything; a message shows a
/// bounded, quoted form.
std::string shown(std::string_view name) {
  constexpr std::size_t kMaxShownBytes = 64;
  return nlohmann::json(truncate_utf8(name, kMaxShownBytes)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace

std::optional<std::string> method_info_problem(const MethodInfo& info) {
  const std::string_view name = info.name;
  if (name.empty()) return std::string{"method name must not be empty"};
  if (name.starts_with("rpc.")) {
    return fmt::format("method name {} is reserved: \"rpc.\" names belong to JSON-RPC itself", shown(name));
  }
  bool segment_start = true;
  for (const char c : name) {
    if (c == '.') {
      if (segment_start) break;  // empty segment
      segment_start = true;
      continue;
    }
    if (segment_start ? !is_segment_start(c) : !is_segment_char(c)) {
      return fmt::format("method name {} must be dotted lowercase segments like \"scan.start\"", shown(name));
    }
    segment_start = false;
  }
  if (segment_start) {
    return fmt::format("method name {} has an empty segment", shown(name));
  }
  if (info.description.empty()) return fmt::format("method {} has no description", name);
  if (info.never_waits && !info.immediate) {
    return fmt::format("method {}: only an immediate method can run within the read of its line (never_waits)", name);
  }
  if (info.description.find_first_of("\r\n") != std::string::npos) {
    return fmt::format("method {}: the description must be one line", name);
  }
  return std::nullopt;
}

nlohmann::json to_json(const MethodInfo& info) {
  return nlohmann::json{{"name", info.name},
                        {"description", info.description},
                        {"requires_control", info.requires_control},
                        {"requires_auth", info.requires_auth},
                        {"immediate", info.immediate}};
}

RpcFailure method_not_found(std::string_view name) {
  return RpcFailure::rpc(RpcError::method_not_found,
                         fmt::format("method not found: {} (system.methods lists them)", shown(name)));
}

RpcFailure handler_threw(std::string_view name, std::string_view what) {
  return RpcFailure::rpc(RpcError::internal_error, fmt::format("internal error in {}: {}", name, what));
}

}  // namespace tachy::protocol
