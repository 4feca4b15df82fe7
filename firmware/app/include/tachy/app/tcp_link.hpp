// SPDX-License-Identifier: Apache-2.0
// The TCP port's framing: one JSON text per line (PROTOCOL.md §1.1).
#pragma once

#include <array>
#include <boost/asio/ip/tcp.hpp>
#include <memory>

#include "tachy/app/session_link.hpp"

namespace tachy::app {

class TcpLink final : public SessionLink {
 public:
  TcpLink(boost::asio::ip::tcp::socket socket, std::size_t max_line_bytes);

  boost::asio::any_io_executor executor() override { return socket_.get_executor(); }
  std::string peer() const override { return peer_; }
  boost::asio::awaitable<ReadStatus> read(std::vector<protocol::FramerEvent>& texts) override;
  void frame(std::string& text) const override { text.push_back('\n'); }
  bool write_now(std::string& framed) override;
  boost::asio::awaitable<std::pair<boost::system::error_code, std::size_t>> write(
      std::deque<std::string>& queue) override;
  void close(CloseReason why) override;

 private:
  boost::asio::ip::tcp::socket socket_;
  std::string peer_;
  protocol::LineFramer framer_;
  bool direct_writes_ = false;  ///< the socket is non-blocking: write_now() may write
  std::array<char, 16 * 1024> buffer_{};
};

}  // namespace tachy::app
