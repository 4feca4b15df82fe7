// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/journal_record.hpp"

#include <doctest/doctest.h>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <deque>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "tachy/core/crc32c.hpp"
#include "tachy/core/journal_export.hpp"
#include "tachy/geometry/dh_chain.hpp"
#include "tachy/geometry/spherical.hpp"

using namespace tachy;
using core::JournalIssue;
using core::JournalRecord;

namespace {

constexpr double kPi = 3.14159265358979323846;

JournalRecord random_record(std::mt19937_64& rng, std::uint64_t id, bool with_optionals) {
  std::uniform_real_distribution<double> hz(0.0, 2 * kPi);
  std::uniform_real_distribution<double> v(0.1, kPi - 0.1);
  std::uniform_real_distribution<double> d(0.5, 300.0);
  JournalRecord r;
  r.id = id;
  r.time_utc = fmt::format("2024-05-01T12:{:02}:{:02}.{:03}Z", id % 60, (id * 7) % 60, id % 1000);
  r.instrument_time_s = 0.001 * static_cast<double>(id) + 1.0 / 3.0;
  r.station = "S1";
  r.edm_mode = with_optionals ? hal::EdmMode::fast : hal::EdmMode::standard;
  r.hz_rad = hz(rng);
  r.v_rad = v(rng);
  r.distance_m = d(rng);
  r.p_instrument = geometry::xyz_from_polar({r.hz_rad, r.v_rad, r.distance_m});
  if (with_optionals) {
    r.job_id = 40 + id;
    r.job_kind = "scan.circle";
    r.p_cad = r.p_instrument + Eigen::Vector3d(101234.5678, 5201234.25, 312.125);
    r.quality_flags = {"no_full_correction", "weak_signal"};
    r.instrument_code = hal::InstrumentCode{1284, "TMC_ACCURACY_GUARANTEE"};
  }
  return r;
}

/// Exact comparison: the line format keeps full round-trip precision.
void check_same(const JournalRecord& a, const JournalRecord& b) {
  CHECK(a.id == b.id);
  CHECK(a.time_utc == b.time_utc);
  CHECK(a.instrument_time_s == b.instrument_time_s);
  CHECK(a.job_id == b.job_id);
  CHECK(a.job_kind == b.job_kind);
  CHECK(a.station == b.station);
  CHECK(a.edm_mode == b.edm_mode);
  CHECK(a.hz_rad == b.hz_rad);
  CHECK(a.v_rad == b.v_rad);
  CHECK(a.distance_m == b.distance_m);
  CHECK(a.p_instrument == b.p_instrument);
  REQUIRE(a.p_cad.has_value() == b.p_cad.has_value());
  if (a.p_cad) CHECK(*a.p_cad == *b.p_cad);
  CHECK(a.quality_flags == b.quality_flags);
  REQUIRE(a.instrument_code.has_value() == b.instrument_code.has_value());
  if (a.instrument_code) {
    CHECK(a.instrument_code->value == b.instrument_code->value);
    CHECK(a.instrument_code->name == b.instrument_code->name);
  }
}

std::size_t count_issue(const core::JournalScan& scan, JournalIssue issue) {
  std::size_t n = 0;
  for (const auto& d : scan.diagnostics) n += d.issue == issue ? 1 : 0;
  return n;
}

/// Splits one CSV row (without its CRLF) per RFC 4180.
std::vector<std::string> split_csv_row(std::string_view row) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < row.size(); ++i) {
    const char c = row[i];
    if (quoted) {
      if (c == '"' && i + 1 < row.size() && row[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else {
      fields.back() += c;
    }
  }
  return fields;
}

std::size_t decimals(const std::string& number) {
  const auto dot = number.find('.');
  return dot == std::string::npos ? 0 : number.size() - dot - 1;
}

}  // namespace

TEST_CASE("records round trip exactly through lines with and without optional fields") {
  std::mt19937_64 rng(20240501);
  std::string text;
  std::vector<JournalRecord> written;
  for (std::uint64_t id = 1; id <= 60; ++id) {
    written.push_back(random_record(rng, id, id % 2 == 0));
    REQUIRE_FALSE(core::check_journal_record(written.back()).has_value());
    const std::string line = core::to_json_line(written.back());
    CHECK(line.rfind("{\"schema\":2,", 0) == 0);
    CHECK(line.back() == '\n');
    CHECK(line.find('\n') == line.size() - 1);  // exactly one line
    text += line;
  }
  const auto scan = core::parse_journal(text);
  CHECK(scan.diagnostics.empty());
  CHECK(scan.valid_prefix_bytes == text.size());
  CHECK(scan.total_bytes == text.size());
  CHECK(scan.last_id == 60);
  CHECK(scan.record_count == 60);
  REQUIRE(scan.records.size() == written.size());
  for (std::size_t i = 0; i < written.size(); ++i) check_same(scan.records[i], written[i]);
  // Absent optionals are omitted, not written as null.
  CHECK(core::to_json_line(written[0]).find("null") == std::string::npos);
  CHECK(core::to_json_line(written[0]).find("xyz_cad") == std::string::npos);
  CHECK(core::to_json_line(written[1]).find("\"xyz_cad\":{") != std::string::npos);
}

TEST_CASE("a record from a measurement uses eqn 4.4 and the station pose") {
  hal::Measurement m;
  m.hz_rad = 0.7;
  m.v_rad = 1.2;
  m.distance_m = 12.5;
  m.mode = hal::EdmMode::average;
  m.time = std::chrono::milliseconds(2500);
  m.flags = hal::quality::kWeakSignal;
  m.instrument_code = hal::InstrumentCode{1284, "TMC_ACCURACY_GUARANTEE"};
  core::JournalContext context;
  context.time_utc = "2024-05-01T12:00:00Z";
  context.station = "north-01";
  context.job_id = 9;
  context.job_kind = "scan.points";
  Eigen::Isometry3d T_cad_instrument = Eigen::Isometry3d::Identity();
  T_cad_instrument.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T_cad_instrument.translation() = Eigen::Vector3d(10.0, -4.0, 1.5);
  context.T_cad_instrument = T_cad_instrument;

  const JournalRecord r = core::journal_record_from_measurement(m, context);
  const Eigen::Vector3d expected = geometry::xyz_from_polar({0.7, 1.2, 12.5});
  CHECK((r.p_instrument - expected).norm() < 1e-12);
  CHECK(r.p_instrument.x() == doctest::Approx(12.5 * std::sin(1.2) * std::sin(0.7)));
  REQUIRE(r.p_cad.has_value());
  CHECK((*r.p_cad - T_cad_instrument * expected).norm() < 1e-12);
  CHECK(r.instrument_time_s == doctest::Approx(2.5));
  CHECK(r.edm_mode == hal::EdmMode::average);
  CHECK(r.quality_flags == std::vector<std::string>{"weak_signal"});
  CHECK(r.job_id == std::optional<std::uint64_t>(9));
  CHECK(r.id == 0);  // assigned by the journal file
  context.T_cad_instrument.reset();
  CHECK_FALSE(core::journal_record_from_measurement(m, context).p_cad.has_value());
}

TEST_CASE("a record from a measurement through a DH model keeps the raw reading, the model's point and its id") {
  hal::Measurement m;
  m.hz_rad = 2.1;
  m.v_rad = 1.4;
  m.distance_m = 87.25;
  const core::InstrumentModel model(geometry::exemplary_device_dh_model());
  core::JournalContext context;
  context.time_utc = "2024-05-01T12:00:00Z";
  context.station = "north-01";
  context.model = &model;
  context.model_id = "dh-0123abcd";
  JournalRecord r = core::journal_record_from_measurement(m, context);
  CHECK(r.hz_rad == 2.1);
  CHECK(r.v_rad == 1.4);
  CHECK(r.distance_m == 87.25);
  CHECK((r.p_instrument - model.point({2.1, 1.4, 87.25})).norm() == 0.0);
  CHECK((r.p_instrument - geometry::xyz_from_polar({2.1, 1.4, 87.25})).norm() > 1e-4);
  CHECK(r.model_id == std::optional<std::string>("dh-0123abcd"));
  r.id = 5;
  const auto scan = core::parse_journal(core::to_json_line(r));
  REQUIRE(scan.records.size() == 1);
  CHECK(scan.records[0].model_id == r.model_id);
  CHECK(scan.records[0].p_instrument == r.p_instrument);
  // The identity writes no model_id: the record reads as before models existed.
  const core::InstrumentModel identity;
  context.model = &identity;
  context.model_id = "identity";
  CHECK_FALSE(core::journal_record_from_measurement(m, context).model_id.has_value());
}

TEST_CASE("every cut of a two record journal yields exactly its complete lines") {
  std::mt19937_64 rng(7);
  const JournalRecord a = random_record(rng, 1, true);
  const JournalRecord b = random_record(rng, 2, false);
  const std::string text = core::to_json_line(a) + core::to_json_line(b);
  const std::size_t end_a = core::to_json_line(a).size();
  const std::size_t end_b = text.size();
  for (std::size_t cut = 0; cut <= text.size(); ++cut) {
    CAPTURE(cut);
    const auto scan = core::parse_journal(std::string_view(text).substr(0, cut));
    const std::size_t complete = cut >= end_b ? 2 : (cut >= end_a ? 1 : 0);
    const std::size_t prefix = cut >= end_b ? end_b : (cut >= end_a ? end_a : 0);
    REQUIRE(scan.records.size() == complete);
    if (complete >= 1) check_same(scan.records[0], a);
    if (complete == 2) check_same(scan.records[1], b);
    CHECK(scan.valid_prefix_bytes == prefix);
    CHECK(scan.valid_prefix_bytes <= cut);
    CHECK(scan.last_id == complete);
    if (cut == prefix) {
      CHECK(scan.diagnostics.empty());
    } else {
      REQUIRE(scan.diagnostics.size() == 1);
      CHECK(scan.diagnostics[0].issue == JournalIssue::torn_tail);
      CHECK(scan.diagnostics[0].byte_offset == prefix);
      CHECK(scan.diagnostics[0].line_number == complete + 1);
      CHECK(scan.diagnostics[0].message.find(std::to_string(cut - prefix) + " bytes") != std::string::npos);
    }
  }
}

TEST_CASE("feeding in random chunks equals parsing the whole text") {
  std::mt19937_64 rng(99);
  std::string text;
  for (std::uint64_t id = 1; id <= 20; ++id) {
    text += core::to_json_line(random_record(rng, id, id % 3 == 0));
    if (id == 7) text += "not json at all\n";
    if (id == 12) text += "{\"schema\":3,\"id\":13,\"future\":true}\n";
  }
  text += "{\"schema\":2,\"id\":21,\"time";  // torn tail
  const auto whole = core::parse_journal(text);
  CHECK(whole.records.size() == 19);  // id 13 is taken by the newer-schema line
  CHECK(count_issue(whole, JournalIssue::bad_line) == 1);
  CHECK(count_issue(whole, JournalIssue::unknown_schema) == 1);
  CHECK(count_issue(whole, JournalIssue::torn_tail) == 1);
  CHECK(count_issue(whole, JournalIssue::id_not_increasing) == 1);  // the schema-2 record 13
  for (int trial = 0; trial < 50; ++trial) {
    std::uniform_int_distribution<std::size_t> chunk(1, trial < 25 ? 8 : 400);
    core::JournalScanner scanner;
    for (std::size_t at = 0; at < text.size();) {
      const std::size_t n = std::min(chunk(rng), text.size() - at);
      scanner.feed(std::string_view(text).substr(at, n));
      at += n;
    }
    const auto streamed = scanner.finish();
    REQUIRE(streamed.records.size() == whole.records.size());
    for (std::size_t i = 0; i < whole.records.size(); ++i) check_same(streamed.records[i], whole.records[i]);
    REQUIRE(streamed.diagnostics.size() == whole.diagnostics.size());
    for (std::size_t i = 0; i < whole.diagnostics.size(); ++i) {
      CHECK(streamed.diagnostics[i].message == whole.diagnostics[i].message);
    }
    CHECK(streamed.valid_prefix_bytes == whole.valid_prefix_bytes);
    CHECK(streamed.last_id == whole.last_id);
  }
}

TEST_CASE("a garbage middle line is reported with its line number and skipped") {
  std::mt19937_64 rng(3);
  const std::string l1 = core::to_json_line(random_record(rng, 1, false));
  const std::string l3 = core::to_json_line(random_record(rng, 2, true));
  const std::string text = l1 + "\x01garbage{{\n" + l3;
  const auto scan = core::parse_journal(text);
  REQUIRE(scan.records.size() == 2);
  CHECK(scan.records[1].id == 2);
  REQUIRE(scan.diagnostics.size() == 1);
  CHECK(scan.diagnostics[0].issue == JournalIssue::bad_line);
  CHECK(scan.diagnostics[0].line_number == 2);
  CHECK(scan.diagnostics[0].byte_offset == l1.size());
  CHECK(scan.diagnostics[0].message.find("line 2") != std::string::npos);
  CHECK(scan.valid_prefix_bytes == text.size());  // a middle line is not truncated

  // The same garbage as the last complete line is a torn tail.
  const auto tail = core::parse_journal(l1 + l3 + "\x01garbage{{\n");
  REQUIRE(tail.diagnostics.size() == 1);
  CHECK(tail.diagnostics[0].issue == JournalIssue::torn_tail);
  CHECK(tail.diagnostics[0].line_number == 3);
  CHECK(tail.valid_prefix_bytes == l1.size() + l3.size());
}

TEST_CASE("invalid lines name the field at fault") {
  std::mt19937_64 rng(5);
  const JournalRecord good = random_record(rng, 1, true);
  const std::string last = core::to_json_line(random_record(rng, 2, false));
  auto with = [&](const char* key, nlohmann::ordered_json value) {
    auto object = core::journal_record_json(good);
    object[key] = std::move(value);
    return core::checked_line(object.dump());
  };
  auto without = [&](const char* key) {
    auto object = core::journal_record_json(good);
    object.erase(key);
    return core::checked_line(object.dump());
  };
  const std::vector<std::pair<std::string, std::string>> cases{
      {with("hz_rad", "0.5"), "hz_rad"},
      {with("id", 1.5), "id"},
      {with("id", 0), "id"},
      {with("schema", 0), "schema"},
      {with("edm_mode", "laser"), "edm_mode"},
      {with("time_utc", "yesterday"), "time_utc"},
      {with("station", "a/b"), "station"},
      {with("distance_m", -1.0), "distance_m"},
      {core::checked_line("{\"schema\":2,\"id\":1,\"distance_m\":1e400}"), "not valid JSON"},  // overflows a double
      {with("xyz_instrument", {{"x", 1.0}, {"y", 2.0}}), "xyz_instrument"},
      {with("instrument_code", {{"value", "x"}, {"name", "y"}}), "instrument_code"},
      {with("quality_flags", {1, 2}), "quality_flags"},
      {without("station"), "station"},
      {"[1,2,3]\n", "object"},
      {"\n", "empty"},
  };
  for (const auto& [line, key] : cases) {
    CAPTURE(line);
    const auto scan = core::parse_journal(line + last);
    REQUIRE(scan.records.size() == 1);
    REQUIRE(scan.diagnostics.size() == 1);
    CHECK(scan.diagnostics[0].issue == JournalIssue::bad_line);
    CHECK(scan.diagnostics[0].message.find(key) != std::string::npos);
  }
}

TEST_CASE("newer schema lines are reported but kept and their ids are not reused") {
  std::mt19937_64 rng(11);
  const std::string l1 = core::to_json_line(random_record(rng, 1, false));
  const std::string future = "{\"schema\":3,\"id\":5,\"something\":\"new\"}\n";
  const auto scan = core::parse_journal(l1 + future);
  CHECK(scan.records.size() == 1);
  REQUIRE(scan.diagnostics.size() == 1);
  CHECK(scan.diagnostics[0].issue == JournalIssue::unknown_schema);
  CHECK(scan.diagnostics[0].line_number == 2);
  CHECK(scan.diagnostics[0].message.find("schema 3") != std::string::npos);
  CHECK(scan.valid_prefix_bytes == l1.size() + future.size());  // never truncated
  CHECK(scan.last_id == 5);
}

TEST_CASE("a record id that does not increase is reported and skipped") {
  std::mt19937_64 rng(13);
  const std::string l1 = core::to_json_line(random_record(rng, 4, false));
  const std::string l2 = core::to_json_line(random_record(rng, 4, true));
  const std::string l3 = core::to_json_line(random_record(rng, 2, true));
  const auto scan = core::parse_journal(l1 + l2 + l3);
  CHECK(scan.records.size() == 1);
  CHECK(count_issue(scan, JournalIssue::id_not_increasing) == 2);
  CHECK(scan.last_id == 4);
  CHECK(scan.valid_prefix_bytes == l1.size() + l2.size() + l3.size());
}

TEST_CASE("an overlong line is rejected without being parsed") {
  std::mt19937_64 rng(17);
  const std::string l1 = core::to_json_line(random_record(rng, 1, false));
  const std::string l3 = core::to_json_line(random_record(rng, 2, false));
  const std::string text = l1 + std::string(core::kMaxJournalLineBytes + 10, 'x') + "\n" + l3;
  for (const std::size_t chunk : {text.size(), std::size_t{1000}, std::size_t{1}}) {
    core::JournalScanner scanner;
    for (std::size_t at = 0; at < text.size(); at += chunk) scanner.feed(std::string_view(text).substr(at, chunk));
    const auto scan = scanner.finish();
    CHECK(scan.records.size() == 2);
    REQUIRE(scan.diagnostics.size() == 1);
    CHECK(scan.diagnostics[0].issue == JournalIssue::bad_line);
    CHECK(scan.diagnostics[0].message.find("longer than") != std::string::npos);
  }
}

TEST_CASE("the scanner keeps only the newest records when bounded") {
  std::mt19937_64 rng(19);
  std::string text;
  for (std::uint64_t id = 1; id <= 10; ++id) text += core::to_json_line(random_record(rng, id, false));
  core::JournalScanner scanner(3);
  scanner.feed(text);
  const auto scan = scanner.finish();
  REQUIRE(scan.records.size() == 3);
  CHECK(scan.records[0].id == 8);
  CHECK(scan.records[2].id == 10);
  CHECK(scan.record_count == 10);
  CHECK(scan.last_id == 10);
}

TEST_CASE("diagnostics are bounded and the rest counted") {
  std::string text;
  for (int i = 0; i < 250; ++i) text += "bad\n";
  std::mt19937_64 rng(23);
  text += core::to_json_line(random_record(rng, 1, false));
  const auto scan = core::parse_journal(text);
  CHECK(scan.records.size() == 1);
  CHECK(scan.diagnostics.size() == core::kMaxJournalDiagnostics);
  CHECK(scan.diagnostics.size() + scan.diagnostics_dropped == 250);
}

TEST_CASE("records that cannot be written are refused with the reason") {
  std::mt19937_64 rng(29);
  const JournalRecord good = random_record(rng, 1, true);
  CHECK_FALSE(core::check_journal_record(good).has_value());
  auto broken = [&](auto change) {
    JournalRecord r = good;
    change(r);
    return core::check_journal_record(r).value_or("");
  };
  CHECK(broken([](JournalRecord& r) { r.id = 0; }).find("id") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.hz_rad = std::nan(""); }).find("hz_rad") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.distance_m = -0.1; }).find("distance_m") != std::string::npos);
  CHECK(broken([](JournalRecord& r) {
          r.p_cad = Eigen::Vector3d(0, std::numeric_limits<double>::infinity(), 0);
        }).find("xyz_cad") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.time_utc = "2024-05-01 12:00:00"; }).find("time_utc") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.time_utc = "2024-13-01T12:00:00Z"; }).find("time_utc") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.time_utc = "2024-05-01T12:00:00.Z"; }).find("time_utc") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.station = "../etc"; }).find("station") != std::string::npos);
  CHECK(broken([](JournalRecord& r) { r.job_kind = std::string(300, 'k'); }).find("job_kind") != std::string::npos);
  for (const char* time : {"2024-05-01T12:00:00Z", "2024-05-01T23:59:60.123456789Z", "1999-12-31T00:00:00.5Z"}) {
    CHECK(broken([&](JournalRecord& r) { r.time_utc = time; }).empty());
  }
  CHECK(core::is_valid_station_name("S1"));
  CHECK(core::is_valid_station_name("north_01.v2-a"));
  CHECK(core::is_valid_station_name(std::string(64, 'a')));
  for (const std::string& bad :
       std::vector<std::string>{"", ".", "..", "a/b", "a\\b", "a b", "st\xc3\xa4", std::string(65, 'a')}) {
    CAPTURE(bad);
    CHECK_FALSE(core::is_valid_station_name(bad));
  }
}

TEST_CASE("the CSV export has an import header and full precision") {
  std::mt19937_64 rng(31);
  std::deque<JournalRecord> records;  // the journal file keeps a deque
  records.push_back(random_record(rng, 1, false));
  records.push_back(random_record(rng, 2, true));
  records.push_back(random_record(rng, 3, true));
  records[2].instrument_code = hal::InstrumentCode{1285, "odd, \"quoted\" name"};
  records[2].p_cad = Eigen::Vector3d(123456.78906, -98765.43216, 0.00004);
  records[2].model_id = "dh-0123abcd";
  const std::string csv = core::export_csv(records);
  CHECK(csv.rfind("id,x_e,y_n,z_h,hz_rad,v_rad,d_m,code,frame,time_utc,job_id,quality_flags,model_id,x_instrument,"
                  "y_instrument,z_instrument,edm_mode,station\r\n",
                  0) == 0);
  std::vector<std::string> rows;
  for (std::size_t at = 0; at < csv.size();) {
    const auto end = csv.find("\r\n", at);
    REQUIRE(end != std::string::npos);
    rows.push_back(csv.substr(at, end - at));
    at = end + 2;
  }
  REQUIRE(rows.size() == 4);
  for (std::size_t i = 0; i < records.size(); ++i) {
    const JournalRecord& r = records[i];
    const auto f = split_csv_row(rows[i + 1]);
    REQUIRE(f.size() == 18);
    CHECK(f[0] == std::to_string(r.id));
    const Eigen::Vector3d& p = r.p_cad ? *r.p_cad : r.p_instrument;
    for (int k = 0; k < 3; ++k) {
      CHECK(decimals(f[1 + k]) == 4);
      CHECK(std::abs(std::strtod(f[1 + k].c_str(), nullptr) - p[k]) <= 0.5e-4 + 1e-9);
    }
    CHECK(decimals(f[4]) == 10);
    CHECK(std::abs(std::strtod(f[4].c_str(), nullptr) - r.hz_rad) <= 0.5e-10 + 1e-15);
    CHECK(std::abs(std::strtod(f[5].c_str(), nullptr) - r.v_rad) <= 0.5e-10 + 1e-15);
    CHECK(std::abs(std::strtod(f[6].c_str(), nullptr) - r.distance_m) <= 0.5e-4 + 1e-9);
    CHECK(f[8] == (r.p_cad ? "cad" : "instrument"));
    CHECK(f[9] == r.time_utc);
    CHECK(f[10] == (r.job_id ? std::to_string(*r.job_id) : ""));
    CHECK(f[12] == r.model_id.value_or("identity"));
    for (int k = 0; k < 3; ++k) {
      CHECK(decimals(f[13 + k]) == 4);
      CHECK(std::abs(std::strtod(f[13 + k].c_str(), nullptr) - r.p_instrument[k]) <= 0.5e-4 + 1e-9);
    }
    CHECK(f[16] == hal::to_string(r.edm_mode));
    CHECK(f[17] == r.station);
  }
  CHECK(split_csv_row(rows[1])[12] == "identity");
  CHECK(split_csv_row(rows[3])[12] == "dh-0123abcd");
  CHECK(split_csv_row(rows[2])[16] == "fast");
  CHECK(split_csv_row(rows[1])[7].empty());
  CHECK(split_csv_row(rows[2])[7] == "TMC_ACCURACY_GUARANTEE");
  CHECK(split_csv_row(rows[2])[11] == "no_full_correction|weak_signal");
  CHECK(split_csv_row(rows[3])[7] == "odd, \"quoted\" name");
  CHECK(rows[3].find("\"odd, \"\"quoted\"\" name\"") != std::string::npos);
  CHECK(split_csv_row(rows[3])[1] == "123456.7891");  // mm-level at 1e5 m
  CHECK(core::export_csv(std::vector<JournalRecord>{}) == core::csv_header());
}

TEST_CASE("CSV fields are quoted only when they need it") {
  CHECK(core::csv_field("plain") == "plain");
  CHECK(core::csv_field("") == "");
  CHECK(core::csv_field("a,b") == "\"a,b\"");
  CHECK(core::csv_field("say \"hi\"") == "\"say \"\"hi\"\"\"");
  CHECK(core::csv_field("two\nlines") == "\"two\nlines\"");
  CHECK(core::csv_field("cr\r") == "\"cr\r\"");
}

TEST_CASE("the JSON export is an array of the record objects") {
  std::mt19937_64 rng(37);
  std::vector<JournalRecord> records;
  for (std::uint64_t id = 1; id <= 5; ++id) records.push_back(random_record(rng, id, id % 2 == 1));
  const auto parsed = nlohmann::json::parse(core::export_json(records));
  REQUIRE(parsed.is_array());
  REQUIRE(parsed.size() == records.size());
  for (std::size_t i = 0; i < records.size(); ++i) {
    CHECK(parsed[i] == nlohmann::json::parse(core::journal_record_json(records[i]).dump()));
    CHECK(parsed[i]["schema"] == 2);
    CHECK(parsed[i]["id"] == records[i].id);
    CHECK(parsed[i]["hz_rad"].get<double>() == records[i].hz_rad);
    // Each element is a journal line's object: it parses back as a record.
    const auto back = core::parse_journal(core::checked_line(parsed[i].dump()));
    REQUIRE(back.records.size() == 1);
    check_same(back.records[0], records[i]);
  }
  CHECK(core::export_json(std::vector<JournalRecord>{}) == "[]");
}

TEST_CASE("crc32c is the Castagnoli CRC") {
  CHECK(core::crc32c("123456789") == 0xE3069283u);  // RFC 3720 B.4 check value
  CHECK(core::crc32c("") == 0u);
  CHECK(core::crc32c(std::string(32, '\0')) == 0x8A9136AAu);  // RFC 3720 B.4: 32 bytes of zeros
}

TEST_CASE("every single damaged byte of a journal is reported, none changes a record silently") {
  std::mt19937_64 rng(41);
  std::vector<JournalRecord> written;
  std::string text;
  std::vector<std::size_t> line_start;
  for (std::uint64_t id = 1; id <= 6; ++id) {
    written.push_back(random_record(rng, id, id % 2 == 0));
    line_start.push_back(text.size());
    text += core::to_json_line(written.back());
  }
  line_start.push_back(text.size());
  std::uniform_int_distribution<int> byte(0, 255);
  std::size_t damaged_reports = 0;
  for (std::size_t at = 0; at < text.size(); ++at) {
    for (const int change : {0x01, 0x20, byte(rng)}) {
      std::string damaged = text;
      damaged[at] = static_cast<char>(damaged[at] ^ (change == 0 ? 0x40 : change));
      CAPTURE(at);
      CAPTURE(damaged);
      const auto scan = core::parse_journal(damaged);
      const std::size_t hit =
          static_cast<std::size_t>(std::upper_bound(line_start.begin(), line_start.end(), at) - line_start.begin() - 1);
      // The records that are read back are exactly the undamaged ones.
      for (const auto& record : scan.records) {
        REQUIRE(record.id >= 1);
        REQUIRE(record.id <= written.size());
        CHECK(record.id != hit + 1);
        check_same(record, written[record.id - 1]);
      }
      CHECK(scan.records.size() >= written.size() - 2);  // a lost '\n' glues two lines
      // The damaged byte lies in a reported range.
      bool reported = false;
      for (const auto& d : scan.diagnostics) {
        reported = reported || (at >= d.byte_offset && at < d.byte_offset + d.byte_count);
        damaged_reports += d.issue == JournalIssue::damaged ? 1 : 0;
      }
      CHECK(reported);
      // No id is handed out twice: a writer continues past the damaged one.
      CHECK(scan.last_id + scan.ids_in_doubt >= written.size());
    }
  }
  CHECK(damaged_reports > text.size());  // most damage is caught by the check itself
}

TEST_CASE("a changed id digit is a damaged record, not a reason to drop the records after it") {
  std::mt19937_64 rng(43);
  std::string text;
  for (std::uint64_t id = 1; id <= 20; ++id) text += core::to_json_line(random_record(rng, id, false));
  const auto at = text.find("\"id\":5,");
  REQUIRE(at != std::string::npos);
  text.replace(at, 7, "\"id\":50005,");
  const auto scan = core::parse_journal(text);
  CHECK(scan.records.size() == 19);
  REQUIRE(scan.diagnostics.size() == 1);
  CHECK(scan.diagnostics[0].issue == JournalIssue::damaged);
  CHECK(scan.diagnostics[0].line_number == 5);
  CHECK(scan.diagnostics[0].message.find("crc32c") != std::string::npos);
  CHECK(scan.last_id == 20);
  CHECK(scan.ids_in_doubt == 0);
  CHECK(scan.valid_prefix_bytes == text.size());  // kept in the file
}

TEST_CASE("a damaged last record is kept in the file and its id is not reused") {
  std::mt19937_64 rng(47);
  std::string text;
  for (std::uint64_t id = 1; id <= 3; ++id) text += core::to_json_line(random_record(rng, id, true));
  text[text.size() - 40] ^= 0x04;
  const auto scan = core::parse_journal(text);
  CHECK(scan.records.size() == 2);
  REQUIRE(scan.diagnostics.size() == 1);
  CHECK(scan.diagnostics[0].issue == JournalIssue::damaged);
  CHECK(scan.diagnostics[0].line_number == 3);
  CHECK(scan.valid_prefix_bytes == text.size());
  CHECK(scan.last_id == 2);
  CHECK(scan.ids_in_doubt == 1);
}

TEST_CASE("ids beyond 2^53 - 1 are refused on writing and reading") {
  std::mt19937_64 rng(53);
  JournalRecord record = random_record(rng, core::kMaxJournalRecordId, false);
  CHECK_FALSE(core::check_journal_record(record).has_value());
  record.id = std::numeric_limits<std::uint64_t>::max();
  CHECK(core::check_journal_record(record).value_or("").find("2^53") != std::string::npos);
  // A line with a valid check but an impossible id is refused with the reason.
  const std::string line = core::checked_line(core::journal_record_json(record).dump());
  const auto scan = core::parse_journal(line + core::to_json_line(random_record(rng, 1, false)));
  CHECK(scan.records.size() == 1);
  REQUIRE(scan.diagnostics.size() == 1);
  CHECK(scan.diagnostics[0].message.find("2^53") != std::string::npos);
  CHECK(scan.last_id == 1);
}

TEST_CASE("schema-1 lines written before the check are still read, a check is always verified") {
  std::mt19937_64 rng(59);
  auto object = core::journal_record_json(random_record(rng, 1, true));
  object["schema"] = 1;
  const std::string legacy = object.dump() + "\n";
  const auto scan = core::parse_journal(legacy);
  CHECK(scan.records.size() == 1);
  CHECK(scan.diagnostics.empty());
  // The current schema without its check is damage.
  const auto current = core::parse_journal(core::journal_record_json(random_record(rng, 1, false)).dump() + "\n" +
                                           core::to_json_line(random_record(rng, 2, false)));
  CHECK(current.records.size() == 1);
  REQUIRE(current.diagnostics.size() == 1);
  CHECK(current.diagnostics[0].message.find("crc32c") != std::string::npos);
}
