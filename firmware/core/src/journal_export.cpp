// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/journal_export.hpp"

#include <fmt/format.h>

#include <iterator>

namespace tachy::core {

std::string_view csv_header() {
  return "id,x_e,y_n,z_h,hz_rad,v_rad,d_m,code,frame,time_utc,job_id,quality_flags,model_id,x_instrument,"
         "y_instrument,z_instrument,edm_mode,station\r\n";
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  out += '"';
  return out;
}

void append_csv_row(std::string& out, const JournalRecord& r) {
  const Eigen::Vector3d& p = r.p_cad ? *r.p_cad : r.p_instrument;
  std::string code;
  if (r.instrument_code) {
    code = r.instrument_code->name.empty() ? std::to_string(r.instrument_code->value) : r.instrument_code->name;
  }
  std::string flags;
  for (const auto& flag : r.quality_flags) {
    if (!flags.empty()) flags += '|';
    flags += flag;
  }
  const Eigen::Vector3d& q = r.p_instrument;
  fmt::format_to(std::back_inserter(out),
                 "{},{:.4f},{:.4f},{:.4f},{:.10f},{:.10f},{:.4f},{},{},{},{},{},{},{:.4f},{:.4f},{:.4f},{},{}\r\n",
                 r.id, p.x(), p.y(), p.z(), r.hz_rad, r.v_rad, r.distance_m, csv_field(code),
                 r.p_cad ? "cad" : "instrument", csv_field(r.time_utc), r.job_id ? std::to_string(*r.job_id) : "",
                 csv_field(flags), csv_field(r.model_id.value_or("identity")), q.x(), q.y(), q.z(),
                 hal::to_string(r.edm_mode), csv_field(r.station));
}

void append_json_element(std::string& out, const JournalRecord& record, bool first) {
  if (!first) out += ',';
  out += journal_record_json(record).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

}  // namespace tachy::core
