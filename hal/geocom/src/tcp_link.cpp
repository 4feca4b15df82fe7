// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/tcp_link.hpp"

#include <boost/asio/buffer.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/write.hpp>
#include <fmt/format.h>
#include <utility>

namespace tachy::geocom {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

namespace {
constexpr std::size_t kReadChunk = 512;
}  // namespace

TcpLink::TcpLink(asio::any_io_executor executor, std::string host, std::uint16_t port)
    : executor_(executor), host_(std::move(host)), port_(port), resolver_(executor), socket_(executor) {}

std::string TcpLink::describe() const { return fmt::format("tcp {}:{}", host_, port_); }

void TcpLink::async_open(LinkHandler handler) {
  if (connected_) {
    asio::post(executor_, [handler = std::move(handler)] { handler({}); });
    return;
  }
  const unsigned generation = ++open_generation_;
  resolver_.async_resolve(
      host_, std::to_string(port_),
      [this, generation, handler = std::move(handler)](const boost::system::error_code& ec,
                                                       const tcp::resolver::results_type& endpoints) mutable {
        if (generation != open_generation_) return handler(asio::error::operation_aborted);
        if (ec) return handler(ec);
        asio::async_connect(socket_, endpoints,
                            [this, generation, handler = std::move(handler)](const boost::system::error_code& cec,
                                                                             const tcp::endpoint&) {
                              if (generation != open_generation_) return handler(asio::error::operation_aborted);
                              if (!cec) {
                                boost::system::error_code ignored;
                                // Lines are tiny and latency matters more than packets.
                                socket_.set_option(tcp::no_delay(true), ignored);
                                connected_ = true;
                              }
                              handler(cec);
                            });
      });
}

void TcpLink::async_read_some(ReadHandler handler) {
  read_buffer_.resize(kReadChunk);
  socket_.async_read_some(asio::buffer(read_buffer_),
                          [this, handler = std::move(handler)](const boost::system::error_code& ec, std::size_t n) {
                            if (ec) connected_ = false;
                            handler(ec, std::string_view(read_buffer_.data(), ec ? 0 : n));
                          });
}

void TcpLink::async_write(std::string bytes, LinkHandler handler) {
  write_buffer_ = std::move(bytes);
  asio::async_write(socket_, asio::buffer(write_buffer_),
                    [this, handler = std::move(handler)](const boost::system::error_code& ec, std::size_t) {
                      if (ec) connected_ = false;
                      handler(ec);
                    });
}

void TcpLink::close() {
  ++open_generation_;
  connected_ = false;
  resolver_.cancel();
  boost::system::error_code ignored;
  socket_.shutdown(tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
}

}  // namespace tachy::geocom
