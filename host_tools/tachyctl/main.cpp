// SPDX-License-Identifier: Apache-2.0
// tachyctl: the terminal client of tachyd (the commands live in cli.cpp).
#include <unistd.h>

#include <iostream>
#include <string>
#include <vector>

#include "tachyctl/cli.hpp"

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  const int code = tachyctl::run(args, std::cout, std::cerr, isatty(STDERR_FILENO) != 0);
  std::cout.flush();
  return code;
}
