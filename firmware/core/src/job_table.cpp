// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/job_table.hpp"

#include <algorithm>

namespace tachy::core {

std::string_view to_string(JobState state) {
  switch (state) {
    case JobState::queued: return "queued";
    case JobState::running: return "running";
    case JobState::done: return "done";
    case JobState::failed: return "failed";
    case JobState::cancelled: return "cancelled";
  }
  return "failed";
}

std::optional<JobId> JobTable::enqueue(std::string kind, nlohmann::json params, std::size_t total) {
  if (queue_.size() >= kMaxQueuedJobs) return std::nullopt;
  const JobId id = next_id_++;
  JobRecord job;
  job.id = id;
  job.kind = std::move(kind);
  job.params = std::move(params);
  job.total = total;
  jobs_.emplace(id, std::move(job));
  queue_.push_back(id);
  return id;
}

std::optional<JobId> JobTable::start_next() {
  if (running_ || queue_.empty()) return std::nullopt;
  const JobId id = queue_.front();
  queue_.pop_front();
  find_mutable(id)->state = JobState::running;
  running_ = id;
  return id;
}

void JobTable::progress(JobId id, std::size_t step, double instrument_time_s) {
  if (auto* job = find_mutable(id)) {
    job->step = step;
    job->instrument_time_s = instrument_time_s;
  }
}

void JobTable::set_total(JobId id, std::size_t total) {
  if (auto* job = find_mutable(id)) job->total = total;
}

void JobTable::finish(JobId id, JobState final_state, nlohmann::json result, std::optional<std::string> error_code,
                      std::string error_message) {
  auto* job = find_mutable(id);
  if (job == nullptr || job->state == JobState::done || job->state == JobState::failed ||
      job->state == JobState::cancelled) {
    return;
  }
  job->state = final_state;
  job->result_bytes = approximate_json_bytes(result);
  retained_bytes_ += job->result_bytes;
  job->result = std::move(result);
  job->error_code = std::move(error_code);
  job->error_message = std::move(error_message);
  if (running_ == id) running_.reset();
  queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
  finished_.push_back(id);
  forget_old_finished();
  evict_old_results(id);
}

bool JobTable::cancel_queued(JobId id) {
  const auto it = std::find(queue_.begin(), queue_.end(), id);
  if (it == queue_.end()) return false;
  finish(id, JobState::cancelled, nlohmann::json::object(), "cancelled", "cancelled before it started");
  return true;
}

std::vector<JobId> JobTable::cancel_all_queued() {
  std::vector<JobId> ids(queue_.begin(), queue_.end());
  for (const JobId id : ids) cancel_queued(id);
  return ids;
}

const JobRecord* JobTable::find(JobId id) const {
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : &it->second;
}

JobRecord* JobTable::find_mutable(JobId id) {
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : &it->second;
}

std::vector<const JobRecord*> JobTable::list() const {
  std::vector<const JobRecord*> out;
  out.reserve(jobs_.size());
  for (const auto& [id, job] : jobs_) out.push_back(&job);
  return out;
}

void JobTable::forget_old_finished() {
  while (finished_.size() > kMaxFinishedJobs) {
    if (const auto* job = find(finished_.front())) retained_bytes_ -= job->result_bytes;
    jobs_.erase(finished_.front());
    finished_.pop_front();
  }
}

void JobTable::evict_old_results(JobId keep) {
  // The newest result is kept whatever its size: the client that ran the job
  // is the one most likely to ask for it.
  for (auto it = finished_.begin(); retained_bytes_ > kMaxRetainedResultBytes && it != finished_.end(); ++it) {
    JobRecord* job = find_mutable(*it);
    if (job == nullptr || *it == keep || job->result_evicted) continue;
    retained_bytes_ -= job->result_bytes;
    job->result = nlohmann::json{
        {"evicted", true},
        {"evicted_bytes", job->result_bytes},
        {"reason", "retained job results are bounded; the oldest were dropped first. The job's measurements are "
                   "in the journal (journal.export; each record names its job_id)"}};
    job->result_bytes = 0;
    job->result_evicted = true;
  }
}

std::size_t approximate_json_bytes(const nlohmann::json& value) {
  constexpr std::size_t kNode = 16;  // sizeof(nlohmann::json)
  switch (value.type()) {
    case nlohmann::json::value_t::string: return kNode + 32 + value.get_ref<const std::string&>().size();
    case nlohmann::json::value_t::binary: return kNode + 48 + value.get_binary().size();
    case nlohmann::json::value_t::array: {
      std::size_t bytes = kNode + 24;
      for (const auto& item : value) bytes += approximate_json_bytes(item);
      return bytes;
    }
    case nlohmann::json::value_t::object: {
      std::size_t bytes = kNode + 48;
      for (const auto& [key, item] : value.items()) bytes += 64 + key.size() + approximate_json_bytes(item);  // map node
      return bytes;
    }
    default: return kNode;
  }
}

nlohmann::json job_status_json(const JobRecord& job) {
  nlohmann::json status = {{"job_id", job.id},
                           {"kind", job.kind},
                           {"state", to_string(job.state)},
                           {"step", job.step},
                           {"total", job.total},
                           {"instrument_time_s", job.instrument_time_s}};
  if (job.error_code) status["error"] = {{"code", *job.error_code}, {"message", job.error_message}};
  if (job.result_evicted) status["result_evicted"] = true;
  return status;
}

}  // namespace tachy::core
