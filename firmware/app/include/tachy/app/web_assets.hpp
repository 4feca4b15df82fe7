// SPDX-License-Identifier: Apache-2.0
// The files under firmware/web, embedded in tachyd at build time
// (cmake/EmbedWebAssets.cmake) and served by the HTTP port.
#pragma once

#include <span>
#include <string_view>

namespace tachy::app {

struct WebAsset {
  std::string_view path;   ///< "/index.html": the file's path below firmware/web
  std::string_view bytes;  ///< the file's content
};

/// Every embedded file, sorted by path.
std::span<const WebAsset> web_assets();

}  // namespace tachy::app
