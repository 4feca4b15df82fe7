// SPDX-License-Identifier: Apache-2.0
// A scan job's points, kept compact while the job table retains the result:
// per point only the journal id of its measurement and the shot's instrument
// time (16 bytes, in one binary JSON value) instead of the point's JSON
// (≈ 1.7 kB as a JSON tree). job.result rebuilds each point from its journal
// record when it pages them (PROTOCOL.md §4.5), so the answer is unchanged;
// a point whose record is no longer among the journal's records in memory
// (JournalFile::kMaxRecordsInMemory) is listed by its id only. Misses (no
// measurement, nothing journalled) stay JSON: they carry their error.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include <nlohmann/json.hpp>

namespace tachy::app {

/// The protocol object of a journalled measurement by id (as
/// Controller::measurement_json), nullopt when the record is not in memory.
using MeasurementLookup = std::function<std::optional<nlohmann::json>(std::uint64_t id)>;

/// Collects a scan's points in path order.
class ScanPoints {
 public:
  void add_measured(std::uint64_t measurement_id, double instrument_time_s);
  /// A missed direction's JSON (with its error).
  void add_missed(nlohmann::json miss);
  /// Writes them into result as `point_refs` (binary) and `misses`.
  void store_into(nlohmann::json& result) &&;

 private:
  std::vector<std::uint8_t> refs_;
  nlohmann::json misses_ = nlohmann::json::array();
};

/// Points of a stored result, nullopt when it holds no compact points.
std::optional<std::size_t> compact_point_count(const nlohmann::json& result);

/// Point i of a stored result as job.result lists it: the measurement's
/// object plus instrument_time_s and index, or the miss. Precondition:
/// i < compact_point_count(result).
nlohmann::json compact_point(const nlohmann::json& result, std::size_t i, const MeasurementLookup& lookup);

}  // namespace tachy::app
