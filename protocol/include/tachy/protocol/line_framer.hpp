// SPDX-License-Identifier: Apache-2.0
// NDJSON framing without I/O: the shell feeds bytes as they arrive from a
// socket, in chunks of any size, and gets complete lines back.
//
// Wire rules (PROTOCOL.md, issue P1): one JSON text per line, terminated by
// "\n"; a "\r" directly before the "\n" is accepted and stripped, so CRLF
// terminals (netcat on Windows, telnet) work. Lines that are empty or hold only
// JSON whitespace (space, tab, CR) carry no JSON text and are skipped.
//
// Bound: a line may hold at most max_line_bytes bytes, not counting its
// terminator. A longer line is not buffered: the framer discards bytes until the
// next "\n" and then reports one LineTooLong event carrying the length of the
// discarded line, after which it continues normally — the connection stays
// usable. The buffer therefore never holds more than max_line_bytes + 1 bytes
// (the +1 is a "\r" whose "\n" has not arrived yet), whatever the peer sends.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace tachy::protocol {

/// A line exceeded the limit and was dropped.
struct LineTooLong {
  /// Length of the dropped line in bytes, without its terminator. 64 bits so
  /// that a peer streaming gigabytes without a newline cannot wrap it on armhf.
  std::uint64_t discarded_bytes = 0;

  friend bool operator==(const LineTooLong&, const LineTooLong&) = default;
};

/// What feeding bytes produces: a complete line (terminator stripped, never
/// containing "\n") or the report of a line that was too long.
using FramerEvent = std::variant<std::string, LineTooLong>;

class LineFramer {
 public:
  static constexpr std::size_t kDefaultMaxLineBytes = 65536;

  /// max_line_bytes must be at least 1; throws std::invalid_argument otherwise.
  explicit LineFramer(std::size_t max_line_bytes = kDefaultMaxLineBytes);

  /// Consumes a chunk and appends the events it completes to `events`, in
  /// stream order. Bytes after the last "\n" stay buffered for the next call.
  void feed(std::string_view chunk, std::vector<FramerEvent>& events);

  /// Convenience form of feed() returning the events.
  [[nodiscard]] std::vector<FramerEvent> feed(std::string_view chunk);

  /// End of stream: returns the unterminated last line (or its LineTooLong
  /// report, when it was being discarded) if there is one, and resets the
  /// framer. Use when the peer half-closes after a final line without "\n".
  [[nodiscard]] std::optional<FramerEvent> finish();

  /// Bytes of the current, unterminated line held in memory (≤ max + 1).
  [[nodiscard]] std::size_t buffered_bytes() const noexcept { return buffer_.size(); }

  /// True while the rest of an over-long line is being dropped; a shell may
  /// use it to decide that a peer is hostile.
  [[nodiscard]] bool discarding() const noexcept { return discarding_; }

  [[nodiscard]] std::size_t max_line_bytes() const noexcept { return max_line_bytes_; }

 private:
  void complete_line(std::vector<FramerEvent>& events);
  void complete_discard(std::vector<FramerEvent>& events);

  std::size_t max_line_bytes_;
  std::string buffer_;              ///< current line while not discarding
  bool discarding_ = false;
  std::uint64_t discarded_bytes_ = 0;  ///< bytes of the dropped line so far, a trailing "\r" included
  bool discarded_ends_in_cr_ = false;  ///< last dropped byte was "\r"
};

}  // namespace tachy::protocol
