// SPDX-License-Identifier: Apache-2.0
// tachyctl as a function: main() passes the process's argv and streams, the
// tests pass strings, so every command is exercised in-process against a
// daemon without spawning anything (and so also under qemu-user, which cannot
// exec a foreign child binary).
#pragma once

#include <ostream>
#include <string>
#include <vector>

namespace tachyctl {

inline constexpr int kExitOk = 0;        ///< the command succeeded
inline constexpr int kExitRpcError = 1;  ///< the daemon answered with a JSON-RPC error (or a job did not end done)
inline constexpr int kExitUsage = 2;     ///< bad command line, or the daemon could not be reached

/// Runs one tachyctl invocation. `args` excludes the program name. Results go
/// to `out`, messages and the progress bar to `err`; `progress_bar` draws the
/// bar (main() sets it when stderr is a terminal). Returns the exit code.
int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, bool progress_bar);

}  // namespace tachyctl
