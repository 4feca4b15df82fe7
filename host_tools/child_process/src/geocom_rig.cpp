// SPDX-License-Identifier: Apache-2.0
#include "tachy/child_process/geocom_rig.hpp"

#include <regex>
#include <stdexcept>

namespace tachy::child_process {

namespace {
constexpr std::chrono::milliseconds kStartTimeout{20000};
}

GeoComRig::GeoComRig(GeoComRigOptions options) : options_(std::move(options)) {
  std::filesystem::create_directories(options_.work_dir);
  start_emulator(options_.emulator_args);
  std::vector<std::string> args{"--hal",           "geocom",
                                "--device",        device_,
                                "--listen",        "127.0.0.1:0",
                                "--journal",       (options_.work_dir / "journal").string(),
                                "--geocom-trace",  trace_path().string()};
  args.insert(args.end(), options_.tachyd_args.begin(), options_.tachyd_args.end());
  std::filesystem::remove(trace_path());
  tachyd_ = std::make_unique<ChildProcess>(options_.tachyd, args, options_.work_dir / "tachyd.log");
  const auto port = wait_for_tachyd_port(*tachyd_, kStartTimeout);
  if (!port) throw std::runtime_error("tachyd did not start:\n" + tachyd_->log_text());
  port_ = *port;
}

void GeoComRig::start_emulator(const std::vector<std::string>& emulator_args) {
  std::vector<std::string> args;
  if (options_.link == GeoComLinkKind::pty) {
    device_ = (options_.work_dir / "ttyGEOCOM").string();
    args = {"--pty", device_};
  } else {
    args = {"--tcp", "127.0.0.1:" + std::to_string(emulator_port_)};
  }
  args.insert(args.end(), emulator_args.begin(), emulator_args.end());
  emulator_ = std::make_unique<ChildProcess>(options_.geocom_sim, args, options_.work_dir / "geocom-sim.log");
  static const std::regex pty_banner{R"(on pty .* -> )"};
  static const std::regex tcp_banner{R"(on tcp 127\.0\.0\.1:(\d+))"};
  const auto banner =
      emulator_->wait_for_log(options_.link == GeoComLinkKind::pty ? pty_banner : tcp_banner, kStartTimeout);
  if (!banner) throw std::runtime_error("tachy-geocom-sim did not start:\n" + emulator_->log_text());
  if (options_.link == GeoComLinkKind::tcp) {
    emulator_port_ = static_cast<std::uint16_t>(std::stoi(*banner));
    device_ = "tcp:127.0.0.1:" + *banner;
  }
}

void GeoComRig::restart_emulator(const std::vector<std::string>& emulator_args) {
  emulator_->stop();
  emulator_.reset();
  start_emulator(emulator_args);
}

std::unique_ptr<protocol_client::Client> GeoComRig::connect() const {
  auto client = protocol_client::Client::connect("127.0.0.1", port_, std::chrono::seconds(5));
  if (auto* error = std::get_if<protocol_client::TransportError>(&client)) {
    throw std::runtime_error("cannot connect to tachyd: " + error->message);
  }
  return std::move(std::get<std::unique_ptr<protocol_client::Client>>(client));
}

}  // namespace tachy::child_process
