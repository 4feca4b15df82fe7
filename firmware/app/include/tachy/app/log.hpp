// SPDX-License-Identifier: Apache-2.0
// Daemon logging: one line per event on stderr, UTC timestamp and level first,
// so journald and a terminal both read it.
#pragma once

#include <fmt/core.h>

#include <string_view>

namespace tachy::app {

enum class LogLevel { debug, info, warning, error };

void log_line(LogLevel level, std::string_view message);

template <typename... Args>
void log_info(fmt::format_string<Args...> format, Args&&... args) {
  log_line(LogLevel::info, fmt::format(format, std::forward<Args>(args)...));
}

template <typename... Args>
void log_warning(fmt::format_string<Args...> format, Args&&... args) {
  log_line(LogLevel::warning, fmt::format(format, std::forward<Args>(args)...));
}

template <typename... Args>
void log_error(fmt::format_string<Args...> format, Args&&... args) {
  log_line(LogLevel::error, fmt::format(format, std::forward<Args>(args)...));
}

}  // namespace tachy::app
