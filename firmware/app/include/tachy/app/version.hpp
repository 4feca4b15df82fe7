// SPDX-License-Identifier: Apache-2.0
#pragma once

#include <string_view>

namespace tachy::app {

// TACHY_VERSION comes from project(VERSION …) in the top-level CMakeLists.txt.
inline constexpr std::string_view kVersion = TACHY_VERSION;

}  // namespace tachy::app
