// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/log.hpp"

#include <fmt/chrono.h>

#include <chrono>
#include <cstdio>

namespace tachy::app {
namespace {

std::string_view level_name(LogLevel level) {
  switch (level) {
    case LogLevel::debug: return "debug";
    case LogLevel::info: return "info";
    case LogLevel::warning: return "warning";
    case LogLevel::error: return "error";
  }
  return "info";
}

}  // namespace

void log_line(LogLevel level, std::string_view message) {
  const auto now = std::chrono::time_point_cast<std::chrono::milliseconds>(std::chrono::system_clock::now());
  fmt::print(stderr, "{:%Y-%m-%dT%H:%M:%S}Z tachyd {}: {}\n", now, level_name(level), message);
  std::fflush(stderr);
}

}  // namespace tachy::app
