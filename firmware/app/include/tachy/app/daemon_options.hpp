// SPDX-License-Identifier: Apache-2.0
// tachyd's command line, parsed into a plain struct so it can be tested
// without starting anything.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace tachy::app {

enum class HalKind { sim, geocom };

struct ListenAddress {
  std::string host = "127.0.0.1";
  std::uint16_t port = 7870;
};

struct DaemonOptions {
  ListenAddress listen;
  HalKind hal = HalKind::sim;
  std::string scene = "lab";          ///< built-in scene name or a mesh file
  std::string profile = "ms60-like";  ///< built-in profile name or a JSON file
  std::uint64_t seed = 1;
  std::string journal_dir = "tachy-journal";
  std::optional<std::string> config_file;
  std::optional<std::string> token_file;
};

/// The outcome of parsing: options to run with, or an exit (help, version or
/// a usage error) with the text to print and the process exit code.
struct ParseExit {
  int exit_code = 0;
  std::string text;
};
using ParseResult = std::variant<DaemonOptions, ParseExit>;

ParseResult parse_daemon_options(const std::vector<std::string>& args);

/// Parses "HOST:PORT" (IPv6 hosts in brackets: "[::1]:7870").
std::optional<ListenAddress> parse_listen_address(const std::string& text);

}  // namespace tachy::app
