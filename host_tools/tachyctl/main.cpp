// SPDX-License-Identifier: Apache-2.0
// tachyctl: the terminal client of tachyd.
#include <CLI/CLI.hpp>
#include <cstdio>

int main(int argc, char** argv) {
  CLI::App cli{
      "tachyctl — drive a tachy controller from a terminal.\n"
      "Connects to tachyd over TCP and speaks its JSON-RPC 2.0 protocol (PROTOCOL.md):\n"
      "ping, info, angles, move, measure, laser, stop, watch, scan, corner, register,\n"
      "calibrate, journal, and `call METHOD PARAMS` for any method. Human-readable\n"
      "tables by default, the raw JSON result with --json.",
      "tachyctl"};
  CLI11_PARSE(cli, argc, argv);
  // No commands exist yet: say so instead of silently succeeding.
  std::fputs(cli.help().c_str(), stderr);
  return 2;
}
