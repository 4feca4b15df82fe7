// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/link_spec.hpp"

#include <algorithm>
#include <charconv>
#include <fmt/format.h>

#include "tachy/geocom/serial_link.hpp"
#include "tachy/geocom/tcp_link.hpp"

namespace tachy::geocom {

namespace {

constexpr std::string_view kTcpPrefix = "tcp:";

std::variant<LinkSpec, std::string> parse_tcp(std::string_view rest, std::string_view device) {
  std::string_view host;
  std::string_view port_text;
  if (!rest.empty() && rest.front() == '[') {
    const auto close = rest.find(']');
    if (close == std::string_view::npos || close + 1 >= rest.size() || rest[close + 1] != ':') {
      return fmt::format("--device {}: expected tcp:[IPv6]:PORT", device);
    }
    host = rest.substr(1, close - 1);
    port_text = rest.substr(close + 2);
  } else {
    const auto colon = rest.rfind(':');
    if (colon == std::string_view::npos || rest.find(':') != colon) {
      return fmt::format("--device {}: expected tcp:HOST:PORT (e.g. tcp:192.168.254.3:1212)", device);
    }
    host = rest.substr(0, colon);
    port_text = rest.substr(colon + 1);
  }
  unsigned port = 0;
  const auto [end, ec] = std::from_chars(port_text.data(), port_text.data() + port_text.size(), port);
  if (host.empty() || port_text.empty() || ec != std::errc{} || end != port_text.data() + port_text.size() ||
      port == 0 || port > 65535) {
    return fmt::format("--device {}: expected tcp:HOST:PORT with a port in 1…65535", device);
  }
  return LinkSpec{TcpSpec{std::string(host), static_cast<std::uint16_t>(port)}};
}

}  // namespace

std::variant<LinkSpec, std::string> parse_link_spec(std::string_view device, unsigned baud) {
  if (device.empty()) return std::string{"--device: empty; give a serial device path or tcp:HOST:PORT"};
  if (device.substr(0, kTcpPrefix.size()) == kTcpPrefix) return parse_tcp(device.substr(kTcpPrefix.size()), device);
  if (std::find(std::begin(kSupportedBauds), std::end(kSupportedBauds), baud) == std::end(kSupportedBauds)) {
    std::string list;
    for (const unsigned b : kSupportedBauds) list += (list.empty() ? "" : ", ") + std::to_string(b);
    return fmt::format("--baud {}: not a supported rate ({})", baud, list);
  }
  return LinkSpec{SerialSpec{std::string(device), baud}};
}

std::unique_ptr<ByteLink> make_link(boost::asio::any_io_executor executor, const LinkSpec& spec) {
  if (const auto* serial = std::get_if<SerialSpec>(&spec)) {
    return std::make_unique<SerialLink>(executor, serial->path, serial->baud);
  }
  const auto& tcp = std::get<TcpSpec>(spec);
  return std::make_unique<TcpLink>(executor, tcp.host, tcp.port);
}

}  // namespace tachy::geocom
