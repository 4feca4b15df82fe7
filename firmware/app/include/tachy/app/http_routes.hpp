// SPDX-License-Identifier: Apache-2.0
// What the HTTP port answers to a plain request (not a WebSocket upgrade):
// the embedded files for GET and HEAD, 404 for any other path, 405 for any
// other method. Pure: the server (http_server.hpp) only carries it out.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "tachy/app/web_assets.hpp"

namespace tachy::app {

/// The WebSocket carrying JSON-RPC on the HTTP port.
inline constexpr std::string_view kRpcPath = "/rpc";

struct HttpAnswer {
  unsigned status = 200;          ///< 200, 304, 404, 405 or 426
  std::string_view content_type;  ///< of the body
  std::string_view body;          ///< an embedded file or a short text (static storage)
  std::string etag;               ///< of a file (quoted), empty otherwise
  bool allow_get_head = false;    ///< 405: the answer carries "Allow: GET, HEAD"
};

/// The answer to `method` on `target` (path and perhaps a query, which is
/// ignored); `if_none_match` is the request's If-None-Match header, an empty
/// string when it has none. "/" is "/index.html".
HttpAnswer answer_request(std::string_view method, std::string_view target, std::string_view if_none_match,
                          std::span<const WebAsset> assets);

/// The Content-Type of a file by its extension (UTF-8 for text).
std::string_view content_type_of(std::string_view path);

/// The ETag of a file's content: a quoted 64-bit FNV-1a in hex.
std::string etag_of(std::string_view bytes);

/// The path of a request target: up to '?' or '#'.
std::string_view path_of(std::string_view target);

/// Whether a WebSocket upgrade may proceed: a client that sends no Origin
/// (no browser) may; a browser page only when it was served by this very
/// host (Origin http://<Host>), so a page of another site the operator
/// visits cannot drive the instrument through the operator's browser.
bool origin_allowed(std::string_view origin, std::string_view host);

}  // namespace tachy::app
