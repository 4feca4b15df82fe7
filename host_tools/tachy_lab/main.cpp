// SPDX-License-Identifier: Apache-2.0
// tachy-lab: experiments on the simulated instrument. The subcommands live in
// their own files (lab_command.hpp).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>

#include "lab_command.hpp"

namespace tachy::lab {

std::vector<LabCommand>& lab_commands() {
  static std::vector<LabCommand> commands;
  return commands;
}

}  // namespace tachy::lab

int main(int argc, char** argv) {
  CLI::App cli{
      "tachy-lab — Monte-Carlo experiments, benchmarks and reports on the simulated instrument.\n"
      "They reproduce the evaluation tables of the thesis this controller implements.",
      "tachy-lab"};
  cli.require_subcommand(1);
  auto& commands = tachy::lab::lab_commands();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<const CLI::App*, tachy::lab::LabRun> runs;
  for (const auto& command : commands) {
    CLI::App* sub = cli.add_subcommand(command.name, command.description);
    runs.emplace(sub, command.setup(*sub));
  }
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // CLI11 answers 0 for --help; every real parse error is a usage error.
    return cli.exit(e) == 0 ? 0 : 2;
  }
  for (const auto& [sub, run] : runs) {
    if (sub->parsed()) {
      try {
        return run();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "tachy-lab %s: %s\n", sub->get_name().c_str(), e.what());
        return 1;
      }
    }
  }
  return 2;
}
