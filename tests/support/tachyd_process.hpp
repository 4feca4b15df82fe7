// SPDX-License-Identifier: Apache-2.0
// The real tachyd binary as a child process, for system tests: started with
// the given arguments, its output in a log file (a pipe would need draining),
// its port read from the "listening on 127.0.0.1:PORT" log line.
#pragma once

#include <doctest/doctest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

namespace tachy::testing {

class TachydProcess {
 public:
  /// Starts `tachyd` with `args` (the program name is added), writing its
  /// output to `log`.
  TachydProcess(const std::string& tachyd, const std::vector<std::string>& args, std::filesystem::path log)
      : log_(std::move(log)) {
    std::filesystem::remove(log_);  // so that an earlier run's "listening" line cannot be read
    std::vector<std::string> argv_strings{tachyd};
    argv_strings.insert(argv_strings.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& arg : argv_strings) argv.push_back(arg.data());
    argv.push_back(nullptr);
    pid_ = fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      const int fd = ::open(log_.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, STDERR_FILENO);
        dup2(fd, STDOUT_FILENO);
      }
      execv(argv[0], argv.data());
      _exit(127);
    }
  }
  ~TachydProcess() { kill_now(); }
  TachydProcess(const TachydProcess&) = delete;
  TachydProcess& operator=(const TachydProcess&) = delete;

  /// The port from the "listening on 127.0.0.1:PORT" log line.
  std::optional<std::uint16_t> wait_for_port(std::chrono::seconds timeout) {
    static const std::regex listening{R"(listening on 127\.0\.0\.1:(\d+))"};
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      std::ifstream in(log_);
      std::string line;
      while (std::getline(in, line)) {
        std::smatch m;
        if (std::regex_search(line, m, listening)) return static_cast<std::uint16_t>(std::stoi(m[1]));
      }
      if (!running()) return std::nullopt;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return std::nullopt;
  }

  /// True while the process has not exited (reaps it once it has).
  bool running() {
    if (pid_ <= 0) return false;
    int status = 0;
    if (waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      return false;
    }
    return true;
  }

  void kill_now() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  pid_t pid() const { return pid_; }

  std::string log_text() const {
    std::ifstream in(log_);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  }

 private:
  std::filesystem::path log_;
  pid_t pid_ = -1;
};

}  // namespace tachy::testing
