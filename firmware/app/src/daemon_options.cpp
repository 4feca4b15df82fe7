// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/daemon_options.hpp"

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <map>

#include "tachy/app/version.hpp"

namespace tachy::app {

std::optional<ListenAddress> parse_listen_address(const std::string& text) {
  std::string host;
  std::string port_text;
  if (!text.empty() && text.front() == '[') {
    const auto close = text.find(']');
    if (close == std::string::npos || close + 1 >= text.size() || text[close + 1] != ':') return std::nullopt;
    host = text.substr(1, close - 1);
    port_text = text.substr(close + 2);
  } else {
    const auto colon = text.rfind(':');
    if (colon == std::string::npos || text.find(':') != colon) return std::nullopt;
    host = text.substr(0, colon);
    port_text = text.substr(colon + 1);
  }
  if (host.empty() || port_text.empty()) return std::nullopt;
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (ec != std::errc{} || end != port_text.data() + port_text.size() || port > 65535) return std::nullopt;
  return ListenAddress{host, static_cast<std::uint16_t>(port)};
}

std::optional<StationOption> parse_station(const std::string& text) {
  std::vector<double> values;
  std::size_t start = 0;
  while (start <= text.size()) {
    const auto comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    double value = 0.0;
    const auto [end, ec] = std::from_chars(item.data(), item.data() + item.size(), value);
    if (item.empty() || ec != std::errc{} || end != item.data() + item.size() || !std::isfinite(value)) {
      return std::nullopt;
    }
    values.push_back(value);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  if (values.size() != 3 && values.size() != 4) return std::nullopt;
  return StationOption{values[0], values[1], values[2], values.size() == 4 ? values[3] : 0.0};
}

ParseResult parse_daemon_options(const std::vector<std::string>& args) {
  DaemonOptions options;
  CLI::App cli{"tachyd — controller daemon for a robotic total station.\n"
               "Serves the instrument over JSON-RPC 2.0 (one JSON text per line) on TCP.",
               "tachyd"};
  cli.set_version_flag("--version", std::string{kVersion});

  std::string listen = "127.0.0.1:7870";
  cli.add_option("--listen", listen, "HOST:PORT to accept clients on")->capture_default_str();
  const std::map<std::string, HalKind> hal_names{{"sim", HalKind::sim}, {"geocom", HalKind::geocom}};
  cli.add_option("--hal", options.hal, "instrument: sim (simulated) or geocom (Leica serial/TCP)")
      ->transform(CLI::CheckedTransformer(hal_names, CLI::ignore_case))
      ->default_str("sim");
  cli.add_option("--scene", options.scene, "simulated world: a built-in scene name or a mesh file")
      ->capture_default_str();
  cli.add_option("--profile", options.profile, "instrument profile: a built-in name or a JSON file")
      ->capture_default_str();
  cli.add_option("--seed", options.seed, "seed of the simulator's random draws")->capture_default_str();
  cli.add_option("--journal", options.journal_dir, "directory of the measurement journal")
      ->capture_default_str();
  cli.add_option("--station-name", options.station_name,
                 "station name; the journal is <journal>/<name>.jsonl ([A-Za-z0-9_.-], ≤ 64)")
      ->capture_default_str();
  std::string station;
  cli.add_option("--station", station,
                 "simulator: instrument position x,y,z [m] and heading [rad] in the scene (default: the scene's)");
  cli.add_option("--time-scale", options.time_scale,
                 "simulator pacing: 0 = instant (virtual time), 1 = real time, 10 = ten times faster")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  // A configuration file holds the same options as the command line, one
  // `name = value` per line (TOML/INI, the long option names without "--");
  // options given on the command line win.
  cli.set_config("--config", "", "configuration file (TOML/INI; keys are the long option names)");
  cli.add_option("--device", options.device,
                 "--hal geocom: the instrument's serial device (/dev/ttyUSB0) or tcp:HOST:PORT");
  cli.add_option("--baud", options.baud, "--hal geocom over serial: baud rate (the instrument's setting)")
      ->capture_default_str();
  cli.add_option("--geocom-trace", options.geocom_trace,
                 "--hal geocom: append every GeoCOM line sent and received, timestamped, to this file");
  cli.add_option("--token-file", options.token_file,
                 "file holding the token clients must present with system.auth")
      ->check(CLI::ExistingFile);
  cli.add_option("--idle-timeout", options.idle_timeout_s,
                 "close a connection that sends nothing for this many seconds (default 300; subscribers "
                 "and connections with a request in flight are exempt)")
      ->check(CLI::Range(1U, 86400U));
  cli.add_option("--max-clients", options.max_clients,
                 "connections served at once (default 64); more are told too_many_clients")
      ->check(CLI::Range(1U, 512U));

  // CLI11 wants argv-style input: program name first, then the arguments in
  // reverse order when given as a vector.
  std::vector<std::string> reversed(args.rbegin(), args.rend());
  try {
    cli.parse(reversed);
  } catch (const CLI::CallForHelp&) {
    return ParseExit{0, cli.help()};
  } catch (const CLI::CallForVersion&) {
    return ParseExit{0, std::string{kVersion} + "\n"};
  } catch (const CLI::ParseError& e) {
    return ParseExit{2, std::string{e.what()} + "\nRun with --help for the options.\n"};
  }
  const auto address = parse_listen_address(listen);
  if (!address) {
    return ParseExit{2, "--listen: expected HOST:PORT (e.g. 127.0.0.1:7870 or [::1]:7870), got '" +
                            listen + "'\n"};
  }
  options.listen = *address;
  if (!station.empty()) {
    options.station = parse_station(station);
    if (!options.station) {
      return ParseExit{2, "--station: expected x,y,z or x,y,z,heading_rad (metres, radians), got '" + station + "'\n"};
    }
  }
  return options;
}

}  // namespace tachy::app
