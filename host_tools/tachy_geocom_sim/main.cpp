// SPDX-License-Identifier: Apache-2.0
// tachy-geocom-sim: the simulated instrument behind a real GeoCOM link.
#include <CLI/CLI.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  CLI::App cli{
      "tachy-geocom-sim — a stateful Leica GeoCOM device emulator.\n"
      "Serves the simulated instrument over the GeoCOM ASCII protocol on a pseudo-terminal\n"
      "or a TCP port, so `tachyd --hal geocom` and any GeoCOM client run unchanged\n"
      "against simulated physics, with optional link-fault injection.",
      "tachy-geocom-sim"};
  CLI11_PARSE(cli, argc, argv);
  // No commands exist yet: say so instead of silently succeeding.
  std::fputs(cli.help().c_str(), stderr);
  return 2;
}
