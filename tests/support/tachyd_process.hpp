// SPDX-License-Identifier: Apache-2.0
// The real tachyd binary as a child process, for system tests: started with
// the given arguments, its output in a log file (a pipe would need draining),
// its port read from the "listening on 127.0.0.1:PORT" log line. A thin face
// on host_tools/child_process (shared with tachy-lab's load and soak tools).
#pragma once

#include <sys/types.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <vector>

#include "tachy/child_process/child_process.hpp"

namespace tachy::testing {

class TachydProcess {
 public:
  /// Starts `tachyd` with `args` (the program name is added), writing its
  /// output to `log`.
  TachydProcess(const std::string& tachyd, const std::vector<std::string>& args, std::filesystem::path log)
      : process_(tachyd, args, std::move(log)) {}
  ~TachydProcess() { kill_now(); }
  TachydProcess(const TachydProcess&) = delete;
  TachydProcess& operator=(const TachydProcess&) = delete;

  /// The port from the "listening on 127.0.0.1:PORT" log line.
  std::optional<std::uint16_t> wait_for_port(std::chrono::seconds timeout) {
    return child_process::wait_for_tachyd_port(process_, timeout);
  }

  /// The HTTP port (--http) from the "at http://127.0.0.1:PORT/" log line.
  std::optional<std::uint16_t> wait_for_http_port(std::chrono::seconds timeout) {
    static const std::regex serving{R"(at http://127\.0\.0\.1:(\d+)/)"};
    const auto port = process_.wait_for_log(serving, timeout);
    if (!port) return std::nullopt;
    return static_cast<std::uint16_t>(std::stoi(*port));
  }

  /// True while the process has not exited (reaps it once it has).
  bool running() { return process_.running(); }

  void kill_now() { process_.kill(); }

  /// The child's pid, -1 once it has been reaped.
  pid_t pid() { return process_.running() ? process_.pid() : -1; }

  std::string log_text() const { return process_.log_text(); }

 private:
  child_process::ChildProcess process_;
};

}  // namespace tachy::testing
