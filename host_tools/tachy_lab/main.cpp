// SPDX-License-Identifier: Apache-2.0
// tachy-lab: experiments on the simulated instrument.
#include <CLI/CLI.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  CLI::App cli{
      "tachy-lab — Monte-Carlo experiments, benchmarks and reports on the simulated instrument.\n"
      "Reproduces the evaluation tables of the thesis this controller implements:\n"
      "support-mcs (corner methods, Table 5.4), register-mcs (registration, Table 6.3),\n"
      "model-error (Tables 4.3/4.4), sim-uncertainty (Table 4.7), and bench (performance).",
      "tachy-lab"};
  CLI11_PARSE(cli, argc, argv);
  // No commands exist yet: say so instead of silently succeeding.
  std::fputs(cli.help().c_str(), stderr);
  return 2;
}
