// SPDX-License-Identifier: Apache-2.0
// The GeoCOM link end to end with the real programs: tachy-geocom-sim on a
// pseudo-terminal or a TCP port, and tachyd --hal geocom on it, listening on
// an ephemeral loopback port with a raw GeoCOM trace. Used by the system
// test (tests/system/geocom_pty_test.cpp) and `tachy-lab link-soak`.
#pragma once

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "tachy/child_process/child_process.hpp"
#include "tachy/protocol_client/client.hpp"

namespace tachy::child_process {

enum class GeoComLinkKind { pty, tcp };

struct GeoComRigOptions {
  std::filesystem::path tachyd;      ///< the tachyd binary
  std::filesystem::path geocom_sim;  ///< the tachy-geocom-sim binary
  std::filesystem::path work_dir;    ///< logs, trace, journal and the pty link; created, left in place
  GeoComLinkKind link = GeoComLinkKind::pty;
  /// Passed to the emulator after the link option (scene, seed, faults…).
  std::vector<std::string> emulator_args;
  /// Passed to tachyd after --hal geocom --device … (profile, station name…).
  std::vector<std::string> tachyd_args;
};

class GeoComRig {
 public:
  /// Starts the emulator, then tachyd on it; throws std::runtime_error with
  /// the program's log when either does not come up within 20 s.
  explicit GeoComRig(GeoComRigOptions options);

  /// Replaces the emulator by a new one on the same link (the same pty path
  /// or TCP port) with other arguments: an instrument switched off and on.
  void restart_emulator(const std::vector<std::string>& emulator_args);

  std::unique_ptr<protocol_client::Client> connect() const;
  std::uint16_t port() const { return port_; }
  /// What tachyd was given as --device.
  const std::string& device() const { return device_; }
  std::filesystem::path trace_path() const { return options_.work_dir / "geocom-trace.log"; }
  ChildProcess& emulator() { return *emulator_; }
  ChildProcess& tachyd() { return *tachyd_; }

 private:
  void start_emulator(const std::vector<std::string>& emulator_args);

  GeoComRigOptions options_;
  std::string device_;
  std::uint16_t emulator_port_ = 0;  ///< tcp: kept across restarts
  std::unique_ptr<ChildProcess> emulator_;
  std::unique_ptr<ChildProcess> tachyd_;
  std::uint16_t port_ = 0;
};

}  // namespace tachy::child_process
