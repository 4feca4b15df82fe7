// SPDX-License-Identifier: Apache-2.0
// A program started as a child process with its stdout and stderr in a log
// file (a pipe would need draining), for the system tests and tachy-lab's
// soaks that run the real binaries against each other. Stopping is bounded:
// SIGTERM, then SIGKILL after a grace period; the destructor always reaps.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <optional>
#include <regex>
#include <string>
#include <vector>

namespace tachy::child_process {

class ChildProcess {
 public:
  /// Starts `program` with `args` (argv[1]…); output goes to `log` (truncated
  /// first, so an earlier run's lines cannot be read). Throws
  /// std::runtime_error when fork fails; a program that cannot be executed
  /// exits with 127 and says so in the log.
  ChildProcess(const std::filesystem::path& program, const std::vector<std::string>& args,
               std::filesystem::path log);
  ~ChildProcess();
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  /// The first submatch 1 (or the whole match) of `pattern` in the log,
  /// waiting up to `timeout`; nullopt when the child exited or time ran out.
  std::optional<std::string> wait_for_log(const std::regex& pattern, std::chrono::milliseconds timeout) const;

  /// True until the child has exited (reaps it when it has).
  bool running();
  /// SIGTERM, up to `grace` for it to exit, then SIGKILL; returns the wait
  /// status (or -1 when it was reaped already).
  int stop(std::chrono::milliseconds grace = std::chrono::milliseconds(2000));
  /// SIGKILL and reap: a crash, no chance to clean up.
  void kill();
  /// Sends `signal` without waiting (SIGSTOP/SIGCONT to freeze a program).
  void signal(int signal);

  pid_t pid() const { return pid_; }
  const std::filesystem::path& log_path() const { return log_; }
  std::string log_text() const;

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
  std::optional<int> status_;
};

/// Resident memory of a process (VmRSS of /proc/PID/status) in kB, -1 when unknown.
long resident_kb(pid_t pid);

/// The port of tachyd's "listening on HOST:PORT" log line.
std::optional<std::uint16_t> wait_for_tachyd_port(const ChildProcess& tachyd, std::chrono::milliseconds timeout);

}  // namespace tachy::child_process
