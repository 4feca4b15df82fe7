// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/tcp_link.hpp"

#include <fmt/core.h>

#include <boost/asio/as_tuple.hpp>
#include <boost/asio/buffer.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/asio/write.hpp>

namespace tachy::app {

namespace asio = boost::asio;

TcpLink::TcpLink(asio::ip::tcp::socket socket, std::size_t max_line_bytes)
    : socket_(std::move(socket)), framer_(max_line_bytes) {
  boost::system::error_code ec;
  const auto endpoint = socket_.remote_endpoint(ec);
  peer_ = ec ? std::string{"?"} : fmt::format("{}:{}", endpoint.address().to_string(), endpoint.port());
  // Non-blocking for the direct writes of write_now(); Asio's own operations
  // are unaffected.
  socket_.non_blocking(true, ec);
  direct_writes_ = !ec;
}

// Each read takes what the kernel holds (up to 16 KiB); the framer cuts it
// into lines and discards an over-long one as it streams in.
asio::awaitable<ReadStatus> TcpLink::read(std::vector<protocol::FramerEvent>& texts) {
  auto [ec, n] = co_await socket_.async_read_some(asio::buffer(buffer_), asio::as_tuple(asio::use_awaitable));
  if (ec == asio::error::eof) {
    // A last line without its newline still counts.
    if (auto last = framer_.finish()) texts.push_back(std::move(*last));
    co_return ReadStatus::ended;
  }
  if (ec) co_return ReadStatus::failed;
  framer_.feed(std::string_view(buffer_.data(), n), texts);
  co_return ReadStatus::input;
}

bool TcpLink::write_now(std::string& framed) {
  // On a connection that keeps up the kernel takes the line whole: no
  // wake-up of the writer, no asynchronous operation (2.3k of tachyd's 23.1k
  // instructions per system.ping, callgrind). An error is left for the
  // writer to meet again and close on, so an event delivered to many
  // sessions never closes one mid-delivery.
  if (!direct_writes_) return false;
  boost::system::error_code ec;
  const std::size_t written = socket_.write_some(asio::buffer(framed), ec);
  if (!ec && written == framed.size()) return true;
  if (!ec) framed.erase(0, written);
  return false;
}

asio::awaitable<std::pair<boost::system::error_code, std::size_t>> TcpLink::write(std::deque<std::string>& queue) {
  // Up to 64 lines in one go, to keep syscalls few.
  std::string batch;
  std::size_t lines = 0;
  while (!queue.empty() && lines < 64) {
    if (batch.empty()) {
      batch = std::move(queue.front());  // one line, the usual case: no copy
    } else {
      batch += queue.front();
    }
    queue.pop_front();
    ++lines;
  }
  auto [ec, written] = co_await asio::async_write(socket_, asio::buffer(batch), asio::as_tuple(asio::use_awaitable));
  (void)written;
  co_return std::pair{ec, batch.size()};
}

void TcpLink::close(CloseReason /*why: TCP has no way to say it*/) {
  boost::system::error_code ignored;
  socket_.shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
  socket_.close(ignored);
}

}  // namespace tachy::app
