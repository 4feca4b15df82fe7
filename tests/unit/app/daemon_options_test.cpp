// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/daemon_options.hpp"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

using namespace tachy::app;

TEST_CASE("defaults: loopback 7870, simulated lab instrument") {
  const auto parsed = parse_daemon_options({});
  REQUIRE(std::holds_alternative<DaemonOptions>(parsed));
  const auto& o = std::get<DaemonOptions>(parsed);
  CHECK(o.listen.host == "127.0.0.1");
  CHECK(o.listen.port == 7870);
  CHECK(o.hal == HalKind::sim);
  CHECK(o.scene == "lab");
  CHECK(o.profile == "ms60-like");
}

TEST_CASE("options are parsed") {
  const auto parsed =
      parse_daemon_options({"--listen", "[::1]:9000", "--hal", "geocom", "--seed", "17", "--scene", "planar"});
  REQUIRE(std::holds_alternative<DaemonOptions>(parsed));
  const auto& o = std::get<DaemonOptions>(parsed);
  CHECK(o.listen.host == "::1");
  CHECK(o.listen.port == 9000);
  CHECK(o.hal == HalKind::geocom);
  CHECK(o.seed == 17);
  CHECK(o.scene == "planar");
}

TEST_CASE("bad input is a usage error with exit code 2") {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--hal", "serial"}, {"--listen", "7870"}, {"--listen", "host:99999"}, {"--seed", "x"},
           {"--no-such-option"}, {"--config", "/nonexistent/tachy.json"}}) {
    const auto parsed = parse_daemon_options(args);
    REQUIRE(std::holds_alternative<ParseExit>(parsed));
    CHECK(std::get<ParseExit>(parsed).exit_code == 2);
    CHECK_FALSE(std::get<ParseExit>(parsed).text.empty());
  }
}

TEST_CASE("help exits 0 and names the options") {
  const auto parsed = parse_daemon_options({"--help"});
  REQUIRE(std::holds_alternative<ParseExit>(parsed));
  CHECK(std::get<ParseExit>(parsed).exit_code == 0);
  CHECK(std::get<ParseExit>(parsed).text.find("--listen") != std::string::npos);
}

TEST_CASE("listen address parsing") {
  CHECK(parse_listen_address("0.0.0.0:1")->port == 1);
  CHECK_FALSE(parse_listen_address(":7870"));
  CHECK_FALSE(parse_listen_address("[::1]7870"));
  CHECK_FALSE(parse_listen_address("::1:7870"));
  CHECK_FALSE(parse_listen_address("host:"));
  CHECK_FALSE(parse_listen_address("host:-1"));
}

TEST_CASE("a configuration file sets options and the command line wins") {
  const auto path = std::filesystem::temp_directory_path() / "tachyd-options-test.toml";
  {
    std::ofstream out(path);
    out << "scene = \"planar\"\nseed = 42\nlisten = \"127.0.0.1:9100\"\n";
  }
  const auto parsed = parse_daemon_options({"--config", path.string(), "--seed", "7"});
  std::filesystem::remove(path);
  REQUIRE(std::holds_alternative<DaemonOptions>(parsed));
  const auto& o = std::get<DaemonOptions>(parsed);
  CHECK(o.scene == "planar");
  CHECK(o.listen.port == 9100);
  CHECK(o.seed == 7);
}

TEST_CASE("station option") {
  CHECK(parse_station("1,2,3")->z_m == 3.0);
  CHECK(parse_station("1,2,3,0.5")->heading_rad == 0.5);
  CHECK_FALSE(parse_station("1,2"));
  CHECK_FALSE(parse_station("1,2,x"));
  CHECK_FALSE(parse_station("1,2,3,4,5"));
  CHECK_FALSE(parse_station("1,,3"));
}

TEST_CASE("geocom options: device baud and trace") {
  const auto parsed = parse_daemon_options(
      {"--hal", "geocom", "--device", "/dev/ttyUSB0", "--baud", "19200", "--geocom-trace", "/tmp/geocom.log"});
  REQUIRE(std::holds_alternative<DaemonOptions>(parsed));
  const auto& o = std::get<DaemonOptions>(parsed);
  CHECK(o.hal == HalKind::geocom);
  CHECK(o.device == "/dev/ttyUSB0");
  CHECK(o.baud == 19200);
  REQUIRE(o.geocom_trace.has_value());
  CHECK(*o.geocom_trace == "/tmp/geocom.log");
  const auto defaults = std::get<DaemonOptions>(parse_daemon_options({}));
  CHECK(defaults.device.empty());
  CHECK(defaults.baud == 115200);
  CHECK_FALSE(defaults.geocom_trace.has_value());
}

TEST_CASE("connection limits: unset keeps the server defaults and bad values are usage errors") {
  const auto defaults = parse_daemon_options({});
  REQUIRE(std::holds_alternative<DaemonOptions>(defaults));
  CHECK_FALSE(std::get<DaemonOptions>(defaults).idle_timeout_s.has_value());
  CHECK_FALSE(std::get<DaemonOptions>(defaults).max_clients.has_value());

  const auto parsed = parse_daemon_options({"--idle-timeout", "2", "--max-clients", "8"});
  REQUIRE(std::holds_alternative<DaemonOptions>(parsed));
  CHECK(std::get<DaemonOptions>(parsed).idle_timeout_s == 2U);
  CHECK(std::get<DaemonOptions>(parsed).max_clients == 8U);

  for (const auto& args : std::vector<std::vector<std::string>>{
           {"--idle-timeout", "0"}, {"--idle-timeout", "-5"}, {"--max-clients", "0"}, {"--max-clients", "100000"}}) {
    CAPTURE(args.front());
    const auto refused = parse_daemon_options(args);
    REQUIRE(std::holds_alternative<ParseExit>(refused));
    CHECK(std::get<ParseExit>(refused).exit_code == 2);
  }
}
