// SPDX-License-Identifier: Apache-2.0
// tachyd's configuration: a --config file (TOML/INI, read by CLI11) of
// arbitrary content. The parser answers with options or a usage error text;
// it never crashes or throws.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "tachy/app/daemon_options.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/tachy-config-fuzz-" + std::to_string(getpid()) + ".toml";
  if (std::FILE* file = std::fopen(path.c_str(), "wb")) {
    std::fwrite(data, 1, size, file);
    std::fclose(file);
  } else {
    return 0;
  }
  const auto parsed = tachy::app::parse_daemon_options({"--config", path});
  if (const auto* exit = std::get_if<tachy::app::ParseExit>(&parsed)) (void)exit->text.size();
  return 0;
}
