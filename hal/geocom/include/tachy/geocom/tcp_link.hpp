// SPDX-License-Identifier: Apache-2.0
// GeoCOM over TCP: instruments on WLAN/LAN (the port is set on the
// instrument; 1212 is common) and serial-to-LAN bridges. The connect itself
// has no deadline here; the channel above bounds it (ChannelOptions::open_timeout).
#pragma once

#include <boost/asio/ip/tcp.hpp>
#include <cstdint>
#include <string>

#include "tachy/geocom/byte_link.hpp"

namespace tachy::geocom {

class TcpLink final : public ByteLink {
 public:
  TcpLink(boost::asio::any_io_executor executor, std::string host, std::uint16_t port);

  void async_open(LinkHandler handler) override;
  void async_read_some(ReadHandler handler) override;
  void async_write(std::string bytes, LinkHandler handler) override;
  void close() override;
  bool is_open() const override { return connected_; }
  std::string describe() const override;

 private:
  boost::asio::any_io_executor executor_;
  std::string host_;
  std::uint16_t port_;
  boost::asio::ip::tcp::resolver resolver_;
  boost::asio::ip::tcp::socket socket_;
  bool connected_ = false;
  unsigned open_generation_ = 0;  ///< close() makes a connect in progress stale
  std::string read_buffer_;
  std::string write_buffer_;
};

}  // namespace tachy::geocom
