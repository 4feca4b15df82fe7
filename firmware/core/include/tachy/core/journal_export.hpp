// SPDX-License-Identifier: Apache-2.0
// Journal export for surveying software: CSV for point imports, JSON for
// everything else. Pure text formatting; the shell decides what to export.
//
// CSV (RFC 4180: comma-separated, CRLF line ends, fields with a comma, quote,
// CR or LF quoted with doubled quotes), one header line, then one row per
// record:
//   id,x_e,y_n,z_h,hz_rad,v_rad,d_m,code,frame,time_utc,job_id,quality_flags,
//   model_id,x_instrument,y_instrument,z_instrument,edm_mode,station
// Why this order: point imports (Leica Infinity's ASCII import with a
// user-defined format, Trimble Business Center, Carlson, Civil 3D "PENZ…")
// map columns by position and nearly all start with point id, Easting,
// Northing, Height; the later columns are mapped or skipped there, and the
// header line is skipped as "1 header line". x_e/y_n/z_h are the registered
// (CAD) coordinates when the record has them, else the instrument-frame ones
// (x east, y north at Hz = 0, z up: eqn. 4.4 matches Leica's E, N, H); the
// frame column says which ("cad" or "instrument"), so a mixed export is never
// mistaken for one frame. Metres with 4 decimals (0.1 mm, still exact to the
// mm at 1e5 m coordinates), radians with 10 decimals (1e-10 rad, far below
// the 2.4e-6 rad of a 0.5" instrument). code is the instrument's return code
// name (its number when unnamed), empty when none; quality_flags are the flag
// names joined by '|'. The columns after quality_flags came later and only
// ever go at the end, so an import mapped by position keeps working: model_id
// names the instrument model that turned the raw readings (hz_rad, v_rad,
// d_m) into the point ("identity" for eqn. 4.4), x/y/z_instrument are that
// point in the instrument frame even when x_e… are CAD coordinates, and
// edm_mode and station are the record's, so that a corrected point can be
// traced back to its readings and recomputed from the CSV alone.
#pragma once

#include <concepts>
#include <ranges>
#include <string>
#include <string_view>

#include "tachy/core/journal_record.hpp"

namespace tachy::core {

/// The header line, CRLF-terminated.
std::string_view csv_header();

/// One field quoted per RFC 4180 when it holds a comma, quote, CR or LF.
std::string csv_field(std::string_view text);

/// Appends one CRLF-terminated row for the record.
void append_csv_row(std::string& out, const JournalRecord& record);

/// Appends the record's JSON object (as in its journal line) to a JSON array
/// being built in out; first = no comma before it.
void append_json_element(std::string& out, const JournalRecord& record, bool first);

/// Header plus one row per record, in the given order.
template <std::ranges::input_range Records>
  requires std::same_as<std::ranges::range_value_t<Records>, JournalRecord>
std::string export_csv(const Records& records) {
  std::string out(csv_header());
  for (const JournalRecord& record : records) append_csv_row(out, record);
  return out;
}

/// A JSON array of the record objects (keys as in the journal lines).
template <std::ranges::input_range Records>
  requires std::same_as<std::ranges::range_value_t<Records>, JournalRecord>
std::string export_json(const Records& records) {
  std::string out = "[";
  bool first = true;
  for (const JournalRecord& record : records) {
    append_json_element(out, record, first);
    first = false;
  }
  out += "]";
  return out;
}

}  // namespace tachy::core
