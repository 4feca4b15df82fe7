// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/http_routes.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <utility>

namespace tachy::app {

namespace {

bool equal_ignoring_case(std::string_view a, std::string_view b) {
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(), [](char x, char y) {
           return std::tolower(static_cast<unsigned char>(x)) == std::tolower(static_cast<unsigned char>(y));
         });
}

/// Whether If-None-Match (a list of ETags, or "*") names `etag`.
bool names_etag(std::string_view if_none_match, std::string_view etag) {
  if (if_none_match == "*") return true;
  std::size_t start = 0;
  while (start < if_none_match.size()) {
    auto end = if_none_match.find(',', start);
    if (end == std::string_view::npos) end = if_none_match.size();
    std::string_view item = if_none_match.substr(start, end - start);
    while (!item.empty() && item.front() == ' ') item.remove_prefix(1);
    while (!item.empty() && item.back() == ' ') item.remove_suffix(1);
    if (item.starts_with("W/")) item.remove_prefix(2);  // weak comparison (RFC 9110 §13.1.2)
    if (item == etag) return true;
    start = end + 1;
  }
  return false;
}

}  // namespace

std::string_view path_of(std::string_view target) { return target.substr(0, target.find_first_of("?#")); }

std::string_view content_type_of(std::string_view path) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 8> kTypes{{
      {".html", "text/html; charset=utf-8"},
      {".js", "text/javascript; charset=utf-8"},
      {".css", "text/css; charset=utf-8"},
      {".json", "application/json"},
      {".svg", "image/svg+xml"},
      {".png", "image/png"},
      {".ico", "image/x-icon"},
      {".txt", "text/plain; charset=utf-8"},
  }};
  for (const auto& [extension, type] : kTypes) {
    if (path.ends_with(extension)) return type;
  }
  return "application/octet-stream";
}

std::string etag_of(std::string_view bytes) {
  std::uint64_t hash = 14695981039346656037ULL;
  for (const char c : bytes) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ULL;
  }
  return fmt::format("\"{:016x}\"", hash);
}

HttpAnswer answer_request(std::string_view method, std::string_view target, std::string_view if_none_match,
                          std::span<const WebAsset> assets) {
  HttpAnswer answer;
  answer.content_type = "text/plain; charset=utf-8";
  if (method != "GET" && method != "HEAD") {
    answer.status = 405;
    answer.body = "only GET and HEAD are served here; JSON-RPC goes over the WebSocket at /rpc\n";
    answer.allow_get_head = true;
    return answer;
  }
  std::string_view path = path_of(target);
  if (path == kRpcPath) {
    answer.status = 426;
    answer.body = "/rpc is a WebSocket: connect with Upgrade: websocket\n";
    return answer;
  }
  if (path == "/") path = "/index.html";
  const auto asset = std::find_if(assets.begin(), assets.end(), [&](const WebAsset& a) { return a.path == path; });
  if (asset == assets.end()) {
    answer.status = 404;
    answer.body = "no such page\n";
    return answer;
  }
  answer.etag = etag_of(asset->bytes);
  answer.content_type = content_type_of(asset->path);
  if (!if_none_match.empty() && names_etag(if_none_match, answer.etag)) {
    answer.status = 304;
    return answer;
  }
  answer.body = asset->bytes;
  return answer;
}

bool origin_allowed(std::string_view origin, std::string_view host) {
  if (origin.empty()) return true;
  constexpr std::string_view kScheme = "http://";
  if (!origin.starts_with(kScheme)) return false;
  return !host.empty() && equal_ignoring_case(origin.substr(kScheme.size()), host);
}

}  // namespace tachy::app
