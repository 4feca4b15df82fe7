// SPDX-License-Identifier: Apache-2.0
// The durable measurement journal of one station: `<dir>/<station>.jsonl`,
// JSON Lines in the format of core/journal_record.hpp. tachyd appends every
// measurement here and only tells clients about it once append() returned
// the record: append() has written the whole line and fdatasync'ed it, so a
// measurement that was acknowledged survives a crash or power loss.
//
// Invariants:
//  - The file only grows by whole lines. A failed write is rolled back
//    (ftruncate to the previous size); if even that fails, or fdatasync
//    fails (the kernel may have dropped the dirty pages, so the file's state
//    is unknown), the journal latches into a failed state and refuses further
//    appends until it is reopened, which re-reads and repairs the file.
//  - open() repairs a torn tail left by a crash: the bytes after the last
//    complete valid line are copied to `<station>.jsonl.torn` (appended,
//    fsync'ed, for inspection) and then truncated away, so the next line
//    starts on a fresh line. Nothing else in the file is ever rewritten.
//  - One writer: open() takes an exclusive flock, a second open of the same
//    journal (another tachyd) fails with a clear error.
//  - Record ids continue after the highest trusted id in the file and the ids
//    in doubt of damaged lines after it (core::JournalScan::ids_in_doubt), so
//    no id is handed out twice; past core::kMaxJournalRecordId appends fail.
//  - Damaged records (a failed crc32c) stay in the file; open_diagnostics()
//    names each one for the daemon's log and journal.list / journal.export.
//  - Memory is bounded: the file is the truth; records() keeps only the newest
//    kMaxRecordsInMemory records (for journal.list / journal.export), and
//    record_count() counts all of them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "tachy/core/journal_record.hpp"

namespace tachy::app {

struct JournalError {
  std::string message;  ///< for people: which file, what failed, why (errno text)
};

template <typename T>
using JournalResult = std::variant<T, JournalError>;

class JournalFile {
 public:
  /// Records kept in memory; ~0.5 KiB each, so about 50 MB at most.
  static constexpr std::size_t kMaxRecordsInMemory = 100'000;

  /// Creates the directory if needed, opens or creates
  /// `<directory>/<station_name>.jsonl`, reads and checks it, repairs a torn
  /// tail. The station name must satisfy core::is_valid_station_name. The
  /// diagnostics of reading the file (torn tail, bad lines, …) are kept in
  /// open_diagnostics() for the daemon to log.
  static JournalResult<JournalFile> open(const std::filesystem::path& directory, std::string_view station_name);

  JournalFile(const JournalFile&) = delete;
  JournalFile& operator=(const JournalFile&) = delete;
  JournalFile(JournalFile&& other) noexcept;
  JournalFile& operator=(JournalFile&& other) noexcept;
  ~JournalFile();

  /// Assigns the next id, writes the record's line and fdatasyncs it. An empty
  /// record.station is set to this journal's station; another station is an
  /// error. On success the record as journalled (with its id) is returned; on
  /// any error nothing of it remains in the file and the id is not used.
  JournalResult<core::JournalRecord> append(core::JournalRecord record);

  /// The newest records (at most kMaxRecordsInMemory), oldest first.
  const std::deque<core::JournalRecord>& records() const { return records_; }
  /// All valid records in the file.
  std::size_t record_count() const { return record_count_; }
  /// Id of the last record (or the last id in doubt), 0 for an empty journal.
  std::uint64_t last_id() const { return last_id_; }
  const std::filesystem::path& path() const { return path_; }
  const std::string& station() const { return station_; }
  /// What open() found: torn tail, bad or newer-schema lines (at most
  /// core::kMaxJournalDiagnostics; open_diagnostics_dropped() more).
  const std::vector<core::JournalDiagnostic>& open_diagnostics() const { return open_diagnostics_; }
  std::size_t open_diagnostics_dropped() const { return open_diagnostics_dropped_; }
  /// Bytes of torn tail open() removed (saved to `<station>.jsonl.torn`).
  std::size_t truncated_bytes() const { return truncated_bytes_; }
  /// True once a write error left the file in an unknown state.
  bool failed() const { return !failure_.empty(); }

 private:
  JournalFile() = default;
  JournalError fail_latched(std::string message);

  int fd_ = -1;
  std::filesystem::path path_;
  std::string station_;
  std::uint64_t last_id_ = 0;
  std::size_t record_count_ = 0;
  std::size_t size_bytes_ = 0;  ///< file size after the last complete line
  std::deque<core::JournalRecord> records_;
  std::vector<core::JournalDiagnostic> open_diagnostics_;
  std::size_t open_diagnostics_dropped_ = 0;
  std::size_t truncated_bytes_ = 0;
  std::string failure_;  ///< why appends are refused; empty while healthy
};

}  // namespace tachy::app
