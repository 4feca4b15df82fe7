// SPDX-License-Identifier: Apache-2.0
#include "tachy/geocom/trace_writer.hpp"

#include <cerrno>
#include <cstring>
#include <ctime>
#include <fmt/format.h>

namespace tachy::geocom {

std::string format_trace_entry(std::chrono::system_clock::time_point when, TraceDirection direction,
                               std::string_view bytes) {
  using namespace std::chrono;
  const auto since_epoch = duration_cast<microseconds>(when.time_since_epoch());
  auto seconds_part = duration_cast<seconds>(since_epoch);
  auto micros = (since_epoch - seconds_part).count();
  if (micros < 0) {  // times before 1970 (never on a real clock) still format sanely
    micros += 1000000;
    seconds_part -= seconds(1);
  }
  const std::time_t t = static_cast<std::time_t>(seconds_part.count());
  std::tm utc{};
  gmtime_r(&t, &utc);
  const char marker = direction == TraceDirection::sent ? '>' : direction == TraceDirection::received ? '<' : '#';
  std::string out = fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:06}Z {} ", utc.tm_year + 1900, utc.tm_mon + 1,
                                utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec, micros, marker);
  for (const char c : bytes) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\r') {
      out += "\\r";
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\\') {
      out += "\\\\";
    } else if (u < 0x20 || u > 0x7e) {
      out += fmt::format("\\x{:02X}", u);
    } else {
      out.push_back(c);
    }
  }
  return out;
}

std::variant<std::unique_ptr<FileTrace>, std::string> FileTrace::open(const std::string& path) {
  std::ofstream out(path, std::ios::app);
  if (!out) return "--geocom-trace " + path + ": cannot open for writing (" + std::strerror(errno) + ")";
  return std::unique_ptr<FileTrace>(new FileTrace(std::move(out)));
}

void FileTrace::record(TraceDirection direction, std::string_view bytes) {
  out_ << format_trace_entry(std::chrono::system_clock::now(), direction, bytes) << '\n';
  out_.flush();
}

}  // namespace tachy::geocom
