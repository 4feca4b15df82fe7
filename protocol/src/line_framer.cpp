// SPDX-License-Identifier: Apache-2.0
#include "tachy/protocol/line_framer.hpp"

#include <stdexcept>

namespace tachy::protocol {
namespace {

bool is_blank(std::string_view line) {
  return line.find_first_not_of(" \t\r") == std::string_view::npos;
}

}  // namespace

LineFramer::LineFramer(std::size_t max_line_bytes) : max_line_bytes_(max_line_bytes) {
  if (max_line_bytes_ == 0) {
    throw std::invalid_argument("LineFramer: max_line_bytes must be at least 1");
  }
}

void LineFramer::feed(std::string_view chunk, std::vector<FramerEvent>& events) {
  while (!chunk.empty()) {
    const std::size_t newline = chunk.find('\n');
    const bool ends_line = newline != std::string_view::npos;
    const std::string_view piece = chunk.substr(0, newline);
    chunk.remove_prefix(ends_line ? newline + 1 : chunk.size());

    if (!discarding_) {
      // Invariant: buffer_ holds at most max + 1 bytes, and max + 1 only when
      // the last one is "\r" (which is stripped if "\n" follows). Anything
      // beyond that can no longer become a valid line.
      const std::size_t total = buffer_.size() + piece.size();
      const char last = piece.empty() ? (buffer_.empty() ? '\0' : buffer_.back()) : piece.back();
      const bool fits = total <= max_line_bytes_ || (total == max_line_bytes_ + 1 && last == '\r');
      if (fits) {
        buffer_.append(piece);
        if (ends_line) complete_line(events);
        continue;
      }
      discarding_ = true;
      discarded_bytes_ = buffer_.size();
      discarded_ends_in_cr_ = !buffer_.empty() && buffer_.back() == '\r';
      buffer_.clear();
    }

    discarded_bytes_ += piece.size();
    if (!piece.empty()) discarded_ends_in_cr_ = piece.back() == '\r';
    if (ends_line) complete_discard(events);
  }
}

std::vector<FramerEvent> LineFramer::feed(std::string_view chunk) {
  std::vector<FramerEvent> events;
  feed(chunk, events);
  return events;
}

std::optional<FramerEvent> LineFramer::finish() {
  std::vector<FramerEvent> events;
  if (discarding_) {
    complete_discard(events);
  } else {
    complete_line(events);
  }
  if (events.empty()) return std::nullopt;
  return std::move(events.front());
}

void LineFramer::complete_line(std::vector<FramerEvent>& events) {
  if (!buffer_.empty() && buffer_.back() == '\r') buffer_.pop_back();
  if (!is_blank(buffer_)) events.emplace_back(std::move(buffer_));
  // A moved-from string is valid but unspecified; make it empty explicitly.
  buffer_.clear();
}

void LineFramer::complete_discard(std::vector<FramerEvent>& events) {
  const std::uint64_t length = discarded_bytes_ - (discarded_ends_in_cr_ ? 1U : 0U);
  events.emplace_back(LineTooLong{length});
  discarding_ = false;
  discarded_bytes_ = 0;
  discarded_ends_in_cr_ = false;
}

}  // namespace tachy::protocol
