// SPDX-License-Identifier: Apache-2.0
// The raw GeoCOM trace (tachyd --geocom-trace FILE): every byte sequence sent
// to and received from the instrument, one entry a line, timestamped in UTC
// to the microsecond, with CR, LF and non-printable bytes escaped so the
// file stays one entry per line:
//
//   2025-01-31T10:15:02.123456Z > \n%R1Q,2107,12:1\r\n
//   2025-01-31T10:15:02.171002Z < %R1P,0,12:0,1.570796326794897,1.570796326794897\r\n
//   2025-01-31T10:15:05.171002Z # timeout: TMC_GetAngle5 (trid 12) after 3000 ms
//
// '>' sent, '<' received, '#' the driver's own notes (timeouts, stale
// replies, reconnects) so a trace explains itself.
#pragma once

#include <chrono>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>
#include <variant>

namespace tachy::geocom {

enum class TraceDirection { sent, received, note };

class TraceSink {
 public:
  virtual ~TraceSink() = default;
  virtual void record(TraceDirection direction, std::string_view bytes) = 0;
};

/// One trace entry without its newline. Pure.
std::string format_trace_entry(std::chrono::system_clock::time_point when, TraceDirection direction,
                               std::string_view bytes);

/// Appends entries to a file, flushed after each (the trace is for debugging
/// a link that may hang or crash the process; losing the tail defeats it).
class FileTrace final : public TraceSink {
 public:
  /// The trace, or a message naming the path and why it cannot be written.
  static std::variant<std::unique_ptr<FileTrace>, std::string> open(const std::string& path);
  void record(TraceDirection direction, std::string_view bytes) override;

 private:
  explicit FileTrace(std::ofstream out) : out_(std::move(out)) {}
  std::ofstream out_;
};

}  // namespace tachy::geocom
