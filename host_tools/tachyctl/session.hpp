// SPDX-License-Identifier: Apache-2.0
// What every tachyctl command works with: the global options, the one
// connection of an invocation, printing results (--json or for people) and
// waiting for jobs. Command groups in their own files (registration_commands.cpp)
// add their subcommands through CommandGroup.
#pragma once

#include <CLI/CLI.hpp>
#include <fmt/core.h>

#include <functional>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "output.hpp"
#include "tachy/protocol_client/client.hpp"
#include "tachyctl/cli.hpp"

namespace tachyctl {

struct Global {
  std::ostream* out = nullptr;  ///< results
  std::ostream* err = nullptr;  ///< the progress bar
  bool progress_bar = false;
  std::string connect = "127.0.0.1:7870";
  std::string token_file;
  bool json_output = false;
  AngleUnit unit = AngleUnit::deg;
  double timeout_s = 120.0;
};

/// A failure that ends the program with an exit code and a message.
struct Exit {
  int code;
  std::string message;
};

/// The connection of one invocation (authenticated when --token-file is given).
class Session {
 public:
  explicit Session(const Global& global);
  /// The result, or throws Exit (kExitRpcError for a JSON-RPC error, kExitUsage for the transport).
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nlohmann::json::object());
  void take_control() { call("control.acquire"); }
  tachy::protocol_client::Client& client() { return *client_; }

 private:
  const Global& global_;
  std::unique_ptr<tachy::protocol_client::Client> client_;
};

/// --json: exactly the result, one line; else people's text made by `human`.
template <typename Human>
void print_as(const Global& g, const nlohmann::json& result, Human human) {
  if (g.json_output) {
    fmt::print(*g.out, "{}\n", result.dump());
  } else {
    human(result);
  }
}

void print_result(const Global& g, const nlohmann::json& result);

/// job.result with every page of a scan's points joined into one result.
nlohmann::json job_result(Session& session, std::uint64_t job_id);

/// Waits for a job to end (drawing a progress bar on a terminal's stderr) and returns job.result.
nlohmann::json wait_for_job(Session& session, const Global& g, std::uint64_t job_id);

/// Takes control, starts `method` and, when `wait`, waits for the job and
/// prints its result with `print_body` (default: the job's points), keeping
/// it in `*result` when given. Exit 0 when the job ended done.
int run_job(Session& session, const Global& g, const std::string& method, const nlohmann::json& params, bool wait,
            const std::function<void(std::ostream&, const nlohmann::json&)>& print_body = {},
            nlohmann::json* result = nullptr);

/// A subcommand added by a command group, and what runs when it was chosen.
struct GroupCommand {
  CLI::App* app = nullptr;
  std::function<int(Session&, Global&)> run;
};

/// cad, register, station (registration_commands.cpp).
std::vector<GroupCommand> add_registration_commands(CLI::App& cli);
/// calibrate (calibrate_command.cpp).
std::vector<GroupCommand> add_calibrate_command(CLI::App& cli);
/// snapshot (snapshot_command.cpp).
std::vector<GroupCommand> add_snapshot_command(CLI::App& cli);
/// faces (faces_command.cpp).
std::vector<GroupCommand> add_faces_command(CLI::App& cli);

}  // namespace tachyctl
