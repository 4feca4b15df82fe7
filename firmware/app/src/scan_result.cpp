// SPDX-License-Identifier: Apache-2.0
#include "tachy/app/scan_result.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace tachy::app {
namespace {

constexpr const char* kRefsKey = "point_refs";
constexpr const char* kMissesKey = "misses";
/// u64 measurement id (0: a miss) + f64 instrument time, native byte order
/// (the bytes never leave this process).
constexpr std::size_t kRefBytes = sizeof(std::uint64_t) + sizeof(double);

struct Ref {
  std::uint64_t id = 0;
  double instrument_time_s = 0.0;
};

Ref ref_at(const std::vector<std::uint8_t>& bytes, std::size_t i) {
  Ref ref;
  std::memcpy(&ref.id, bytes.data() + i * kRefBytes, sizeof ref.id);
  std::memcpy(&ref.instrument_time_s, bytes.data() + i * kRefBytes + sizeof ref.id, sizeof ref.instrument_time_s);
  return ref;
}

}  // namespace

void ScanPoints::add_measured(std::uint64_t measurement_id, double instrument_time_s) {
  const std::size_t at = refs_.size();
  refs_.resize(at + kRefBytes);
  std::memcpy(refs_.data() + at, &measurement_id, sizeof measurement_id);
  std::memcpy(refs_.data() + at + sizeof measurement_id, &instrument_time_s, sizeof instrument_time_s);
}

void ScanPoints::add_missed(nlohmann::json miss) {
  add_measured(0, std::numeric_limits<double>::quiet_NaN());
  misses_.push_back(std::move(miss));
}

void ScanPoints::store_into(nlohmann::json& result) && {
  refs_.shrink_to_fit();
  result[kRefsKey] = nlohmann::json::binary(std::move(refs_));
  result[kMissesKey] = std::move(misses_);
}

std::optional<std::size_t> compact_point_count(const nlohmann::json& result) {
  const auto refs = result.find(kRefsKey);
  if (refs == result.end() || !refs->is_binary()) return std::nullopt;
  return refs->get_binary().size() / kRefBytes;
}

nlohmann::json compact_point(const nlohmann::json& result, std::size_t i, const MeasurementLookup& lookup) {
  const Ref ref = ref_at(result[kRefsKey].get_binary(), i);
  if (ref.id == 0) {
    const auto& misses = result[kMissesKey];
    const auto it = std::lower_bound(misses.begin(), misses.end(), i, [](const nlohmann::json& miss, std::size_t index) {
      return miss["index"].get<std::size_t>() < index;
    });
    if (it != misses.end() && (*it)["index"] == i) return *it;
    return {{"index", i}};  // not reached: every miss is stored with its index
  }
  nlohmann::json point = lookup(ref.id).value_or(nlohmann::json{{"id", ref.id}, {"record_in_memory", false}});
  point["instrument_time_s"] = ref.instrument_time_s;
  point["index"] = i;
  return point;
}

}  // namespace tachy::app
