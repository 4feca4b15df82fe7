// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/journal_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <iterator>
#include <system_error>
#include <utility>

namespace tachy::app {
namespace {

constexpr std::size_t kReadChunkBytes = 64 * 1024;

std::string errno_text(int error) { return std::error_code(error, std::generic_category()).message(); }

/// Closes a descriptor on every path out of a scope.
class FdGuard {
 public:
  explicit FdGuard(int fd) : fd_(fd) {}
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  ~FdGuard() {
    if (fd_ >= 0) ::close(fd_);
  }
  int get() const { return fd_; }
  int release() { return std::exchange(fd_, -1); }

 private:
  int fd_;
};

/// Writes all of data at the fd's position (its end for O_APPEND), resuming
/// after partial writes and EINTR. Returns 0 or the errno of the failure.
int write_all(int fd, std::string_view data) {
  while (!data.empty()) {
    const ssize_t n = ::write(fd, data.data(), data.size());
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;  // no progress and no error: never loop forever
    data.remove_prefix(static_cast<std::size_t>(n));
  }
  return 0;
}

/// Makes a directory entry durable: a newly created file or directory is
/// only guaranteed to exist after a crash once its parent is fsync'ed.
int fsync_directory(const std::filesystem::path& directory) {
  FdGuard dir(::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (dir.get() < 0) return errno;
  return ::fsync(dir.get()) == 0 ? 0 : errno;
}

/// Appends the torn bytes to the sidecar before they are truncated away, so
/// that nothing is destroyed unseen.
int save_torn_tail(int fd, std::size_t from, std::size_t to, const std::filesystem::path& sidecar) {
  FdGuard out(::open(sidecar.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
  if (out.get() < 0) return errno;
  std::array<char, kReadChunkBytes> buffer{};
  std::size_t offset = from;
  while (offset < to) {
    const std::size_t want = std::min(buffer.size(), to - offset);
    const ssize_t n = ::pread(fd, buffer.data(), want, static_cast<off_t>(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;  // the file shrank under us
    if (const int error = write_all(out.get(), {buffer.data(), static_cast<std::size_t>(n)}); error != 0) return error;
    offset += static_cast<std::size_t>(n);
  }
  if (const int error = write_all(out.get(), "\n"); error != 0) return error;  // keep saved tails apart
  return ::fsync(out.get()) == 0 ? 0 : errno;
}

}  // namespace

JournalResult<JournalFile> JournalFile::open(const std::filesystem::path& directory, std::string_view station_name) {
  if (!core::is_valid_station_name(station_name)) {
    return JournalError{fmt::format(
        "invalid station name \"{}\": use 1 to 64 characters of A-Z a-z 0-9 _ . - (it becomes the journal's file "
        "name, so no path separators)",
        station_name)};
  }
  std::error_code ec;
  const bool created_directory = std::filesystem::create_directories(directory, ec);
  if (ec) {
    return JournalError{fmt::format("cannot create journal directory {}: {}", directory.string(), ec.message())};
  }
  if (!std::filesystem::is_directory(directory, ec)) {
    return JournalError{fmt::format("journal directory {} is not a directory", directory.string())};
  }

  JournalFile journal;
  journal.station_ = std::string(station_name);
  journal.path_ = directory / (journal.station_ + ".jsonl");
  FdGuard fd(::open(journal.path_.c_str(), O_RDWR | O_CREAT | O_APPEND | O_CLOEXEC, 0644));
  if (fd.get() < 0) {
    return JournalError{fmt::format("cannot open journal {}: {}", journal.path_.string(), errno_text(errno))};
  }
  if (::flock(fd.get(), LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    if (error == EWOULDBLOCK) {
      return JournalError{fmt::format("journal {} is in use by another process", journal.path_.string())};
    }
    return JournalError{fmt::format("cannot lock journal {}: {}", journal.path_.string(), errno_text(error))};
  }
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0 || !S_ISREG(info.st_mode)) {
    return JournalError{fmt::format("journal {} is not a regular file", journal.path_.string())};
  }

  core::JournalScanner scanner(kMaxRecordsInMemory);
  std::array<char, kReadChunkBytes> buffer{};
  for (std::size_t offset = 0;;) {
    const ssize_t n = ::pread(fd.get(), buffer.data(), buffer.size(), static_cast<off_t>(offset));
    if (n < 0) {
      if (errno == EINTR) continue;
      return JournalError{fmt::format("cannot read journal {}: {}", journal.path_.string(), errno_text(errno))};
    }
    if (n == 0) break;
    scanner.feed({buffer.data(), static_cast<std::size_t>(n)});
    offset += static_cast<std::size_t>(n);
  }
  core::JournalScan scan = scanner.finish();

  if (scan.valid_prefix_bytes < scan.total_bytes) {
    auto sidecar = journal.path_;
    sidecar += ".torn";
    if (const int error = save_torn_tail(fd.get(), scan.valid_prefix_bytes, scan.total_bytes, sidecar); error != 0) {
      return JournalError{fmt::format("journal {} has a torn tail of {} bytes at byte {}, but saving it to {} failed "
                                      "({}); the file was left unchanged",
                                      journal.path_.string(), scan.total_bytes - scan.valid_prefix_bytes,
                                      scan.valid_prefix_bytes, sidecar.string(), errno_text(error))};
    }
    if (::ftruncate(fd.get(), static_cast<off_t>(scan.valid_prefix_bytes)) != 0 || ::fdatasync(fd.get()) != 0) {
      return JournalError{fmt::format("cannot truncate the torn tail of journal {} at byte {}: {}",
                                      journal.path_.string(), scan.valid_prefix_bytes, errno_text(errno))};
    }
    journal.truncated_bytes_ = scan.total_bytes - scan.valid_prefix_bytes;
  }
  if (const int error = fsync_directory(directory); error != 0) {
    return JournalError{fmt::format("cannot sync journal directory {}: {}", directory.string(), errno_text(error))};
  }
  if (created_directory) {
    // The directory itself is new: its entry in the parent must be durable too.
    const auto parent = std::filesystem::absolute(directory, ec).parent_path();
    if (!ec) static_cast<void>(fsync_directory(parent));  // best effort: the parent may be read-only
  }

  journal.size_bytes_ = scan.valid_prefix_bytes;
  // Clamped, so the sum cannot wrap (a newer-schema line may carry any id):
  // append() refuses every id past kMaxJournalRecordId anyway.
  journal.last_id_ = std::min(scan.last_id, core::kMaxJournalRecordId) +
                     std::min(scan.ids_in_doubt, core::kMaxJournalRecordId);
  journal.record_count_ = scan.record_count;
  journal.records_.assign(std::make_move_iterator(scan.records.begin()), std::make_move_iterator(scan.records.end()));
  journal.open_diagnostics_ = std::move(scan.diagnostics);
  journal.open_diagnostics_dropped_ = scan.diagnostics_dropped;
  journal.fd_ = fd.release();
  return journal;
}

JournalFile::JournalFile(JournalFile&& other) noexcept
    : fd_(std::exchange(other.fd_, -1)),
      path_(std::move(other.path_)),
      station_(std::move(other.station_)),
      last_id_(other.last_id_),
      record_count_(other.record_count_),
      size_bytes_(other.size_bytes_),
      records_(std::move(other.records_)),
      open_diagnostics_(std::move(other.open_diagnostics_)),
      open_diagnostics_dropped_(other.open_diagnostics_dropped_),
      truncated_bytes_(other.truncated_bytes_),
      failure_(std::move(other.failure_)) {}

JournalFile& JournalFile::operator=(JournalFile&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = std::exchange(other.fd_, -1);
    path_ = std::move(other.path_);
    station_ = std::move(other.station_);
    last_id_ = other.last_id_;
    record_count_ = other.record_count_;
    size_bytes_ = other.size_bytes_;
    records_ = std::move(other.records_);
    open_diagnostics_ = std::move(other.open_diagnostics_);
    open_diagnostics_dropped_ = other.open_diagnostics_dropped_;
    truncated_bytes_ = other.truncated_bytes_;
    failure_ = std::move(other.failure_);
  }
  return *this;
}

JournalFile::~JournalFile() {
  if (fd_ >= 0) ::close(fd_);  // also releases the flock
}

JournalError JournalFile::fail_latched(std::string message) {
  failure_ = message;
  return JournalError{fmt::format("{}; the journal refuses further records until it is reopened", message)};
}

JournalResult<core::JournalRecord> JournalFile::append(core::JournalRecord record) {
  if (fd_ < 0) return JournalError{"journal is not open (moved from)"};
  if (failed()) {
    return JournalError{fmt::format("journal {} is unusable after an earlier error ({}); reopen it", path_.string(),
                                    failure_)};
  }
  if (record.station.empty()) record.station = station_;
  if (record.station != station_) {
    return JournalError{fmt::format("record of station \"{}\" cannot go into the journal of station \"{}\"",
                                    record.station, station_)};
  }
  if (last_id_ >= core::kMaxJournalRecordId) {
    return JournalError{fmt::format("journal {} has used every record id up to {} (2^53 - 1): start a new journal "
                                    "(another station name or journal directory); record not journalled",
                                    path_.string(), core::kMaxJournalRecordId)};
  }
  record.id = last_id_ + 1;
  if (auto problem = core::check_journal_record(record)) {
    return JournalError{fmt::format("record rejected, not journalled: {}", *problem)};
  }
  const std::string line = core::to_json_line(record);
  if (line.size() > core::kMaxJournalLineBytes) {
    return JournalError{fmt::format("record rejected, not journalled: its line of {} bytes exceeds {} bytes",
                                    line.size(), core::kMaxJournalLineBytes)};
  }

  if (const int error = write_all(fd_, line); error != 0) {
    const std::string what =
        fmt::format("cannot write journal {}: {}; record {} is not journalled", path_.string(), errno_text(error), record.id);
    // Roll a partial line back, or the next line would be glued onto it.
    if (::ftruncate(fd_, static_cast<off_t>(size_bytes_)) != 0) {
      return fail_latched(fmt::format("{}, and removing the partial line failed: {}", what, errno_text(errno)));
    }
    return JournalError{what};
  }
  if (::fdatasync(fd_) != 0) {
    const int error = errno;
    // After a failed fdatasync the kernel may have discarded the dirty pages:
    // whether the line is on disk is unknown, so stop trusting this handle.
    static_cast<void>(::ftruncate(fd_, static_cast<off_t>(size_bytes_)));
    return fail_latched(fmt::format("cannot sync journal {}: {}; record {} is not journalled", path_.string(),
                                    errno_text(error), record.id));
  }

  size_bytes_ += line.size();
  last_id_ = record.id;
  ++record_count_;
  if (records_.size() == kMaxRecordsInMemory) records_.pop_front();
  records_.push_back(record);
  return record;
}

}  // namespace tachy::app
