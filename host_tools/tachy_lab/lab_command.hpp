// SPDX-License-Identifier: Apache-2.0
// tachy-lab's subcommands register themselves: each lives in its own file and
// declares one `const LabCommandRegistration` at namespace scope, so adding an
// experiment never touches main.cpp.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace tachy::lab {

/// Runs a parsed subcommand; returns the process exit code
/// (0 success, 1 the experiment failed, 2 usage).
using LabRun = std::function<int()>;

struct LabCommand {
  std::string name;
  std::string description;
  /// Declares the subcommand's options on `sub` (binding them to state it
  /// owns) and returns what runs once they are parsed.
  std::function<LabRun(CLI::App& sub)> setup;
};

/// Every registered subcommand, in registration order.
std::vector<LabCommand>& lab_commands();

struct LabCommandRegistration {
  explicit LabCommandRegistration(LabCommand command) { lab_commands().push_back(std::move(command)); }
};

}  // namespace tachy::lab
