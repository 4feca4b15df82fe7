// SPDX-License-Identifier: Apache-2.0
// Bookkeeping of jobs: ids, kinds, states, progress and results. Pure; the
// shell runs the jobs and reports to this table.
//
// Bounds: at most kMaxQueuedJobs wait behind the running one; finished jobs
// are kept for job.status / job.result until kMaxFinishedJobs newer ones have
// finished (oldest forgotten first). Their results together stay under
// kMaxRetainedResultBytes (approximate_json_bytes): past it the oldest
// results are evicted (the job stays listed; its result says so).
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace tachy::core {

using JobId = std::uint64_t;

enum class JobState { queued, running, done, failed, cancelled };

std::string_view to_string(JobState state);

struct JobRecord {
  JobId id = 0;
  std::string kind;        ///< e.g. "scan.circle"
  nlohmann::json params;   ///< as accepted, for job.status and the journal
  JobState state = JobState::queued;
  std::size_t step = 0;    ///< operations completed
  std::size_t total = 0;   ///< operations planned
  double instrument_time_s = 0.0;  ///< instrument time spent so far
  std::optional<nlohmann::json> result;  ///< set when done (partial when failed/cancelled)
  std::optional<std::string> error_code;  ///< stable code when failed
  std::string error_message;
  std::size_t result_bytes = 0;  ///< approximate_json_bytes of result while retained
  bool result_evicted = false;   ///< result dropped to bound the retained bytes
};

/// Heap bytes a JSON value takes, roughly (nlohmann's nodes, strings and
/// binary payloads): the measure of what retained results cost.
std::size_t approximate_json_bytes(const nlohmann::json& value);

class JobTable {
 public:
  static constexpr std::size_t kMaxQueuedJobs = 16;
  static constexpr std::size_t kMaxFinishedJobs = 64;
  /// 16 MiB: 64 scans of 10 000 points in their compact form (app/scan_result.hpp,
  /// ≈ 0.16 MB each) fit; results as JSON trees (≈ 17 MB each) would not.
  static constexpr std::size_t kMaxRetainedResultBytes = std::size_t{16} << 20;

  /// Adds a job in state queued; nullopt when the queue is full.
  std::optional<JobId> enqueue(std::string kind, nlohmann::json params, std::size_t total);

  /// The oldest queued job, now running; nullopt when none is queued or one runs.
  std::optional<JobId> start_next();

  void progress(JobId id, std::size_t step, double instrument_time_s);
  void set_total(JobId id, std::size_t total);
  void finish(JobId id, JobState final_state, nlohmann::json result, std::optional<std::string> error_code = {},
              std::string error_message = {});

  /// Cancels a queued job at once (true); a running one must be stopped by
  /// the shell, which then calls finish(…, cancelled).
  bool cancel_queued(JobId id);
  /// Cancels every queued job (instrument.stop); returns their ids.
  std::vector<JobId> cancel_all_queued();

  const JobRecord* find(JobId id) const;
  std::optional<JobId> running() const { return running_; }
  /// Every known job, oldest first.
  std::vector<const JobRecord*> list() const;
  /// Sum of result_bytes over the retained results.
  std::size_t retained_result_bytes() const { return retained_bytes_; }

 private:
  JobRecord* find_mutable(JobId id);
  void forget_old_finished();
  void evict_old_results(JobId keep);

  JobId next_id_ = 1;
  std::map<JobId, JobRecord> jobs_;
  std::deque<JobId> queue_;
  std::deque<JobId> finished_;
  std::optional<JobId> running_;
  std::size_t retained_bytes_ = 0;
};

/// {job_id, kind, state, step, total, instrument_time_s[, error]} for the protocol.
nlohmann::json job_status_json(const JobRecord& job);

}  // namespace tachy::core
