// SPDX-License-Identifier: Apache-2.0
// Where the instrument is: `--device /dev/ttyUSB0 --baud 115200` (serial,
// also ptys and Bluetooth SPP ttys) or `--device tcp:HOST:PORT` (WLAN/LAN
// instruments and serial-to-LAN bridges; IPv6 hosts in brackets).
#pragma once

#include <boost/asio/any_io_executor.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <variant>

#include "tachy/geocom/byte_link.hpp"

namespace tachy::geocom {

/// Baud rates a serial link accepts (those Leica instruments offer and termios names).
inline constexpr unsigned kSupportedBauds[] = {1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400};
inline constexpr unsigned kDefaultBaud = 115200;

struct SerialSpec {
  std::string path;
  unsigned baud = kDefaultBaud;
};

struct TcpSpec {
  std::string host;
  std::uint16_t port = 0;
};

using LinkSpec = std::variant<SerialSpec, TcpSpec>;

/// The spec, or a message saying what is wrong with `device` or `baud`.
std::variant<LinkSpec, std::string> parse_link_spec(std::string_view device, unsigned baud = kDefaultBaud);

std::unique_ptr<ByteLink> make_link(boost::asio::any_io_executor executor, const LinkSpec& spec);

}  // namespace tachy::geocom
