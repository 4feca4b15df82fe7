// SPDX-License-Identifier: Apache-2.0
// tachyctl's commands. One connection per invocation; commands that move,
// measure, switch the laser, scan or cancel take control first.
//
// Exit codes: 0 success, 1 the daemon answered with a JSON-RPC error (message
// on stderr), 2 usage or connection errors. With --json, stdout holds exactly
// the JSON-RPC result (one per line; a paged journal export prints one result
// per page).
#include "tachyctl/cli.hpp"

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <fmt/ostream.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "session.hpp"

namespace tachyctl {
namespace {

using namespace std::chrono_literals;
using nlohmann::json;

/// A corner.measure result: the point, its stated uncertainty and how it was measured.
void print_corner(std::ostream& out, const json& r) {
  if (r.contains("point")) {
    const auto& p = r["point"];
    fmt::print(out, "corner ({}): x {:.4f} m  y {:.4f} m  z {:.4f} m  sigma {:.2f} mm\n", r.value("method", std::string{}),
               p.value("x", 0.0), p.value("y", 0.0), p.value("z", 0.0), 1e3 * r.value("sigma_m", 0.0));
    fmt::print(out, "{} shots, support at {:.1f} mm from the corner on average\n",
               r.value("measurements", json::array()).size(), 1e3 * r.value("support_distance_m", 0.0));
  }
  print_integrity(out, r);
}

/// A JSON array of directions [hz, v] or {"hz", "v"} in `unit`, given inline
/// or as a file (`option` names it in errors), as the protocol's {hz, v} in rad.
std::vector<json> read_targets(const std::string& source, AngleUnit unit, const std::string& option = "--targets") {
  std::string text = source;
  if (!source.empty() && source.front() != '[') {
    std::ifstream in(source);
    if (!in) throw Exit{kExitUsage, option + ": not a JSON array and not a readable file: " + source};
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  const json parsed = json::parse(text, nullptr, false);
  if (!parsed.is_array()) throw Exit{kExitUsage, option + ": expected a JSON array of [hz, v] or {\"hz\",\"v\"}"};
  std::vector<json> targets;
  for (const auto& t : parsed) {
    double hz = 0.0;
    double v = 0.0;
    if (t.is_array() && t.size() == 2 && t[0].is_number() && t[1].is_number()) {
      hz = t[0].get<double>();
      v = t[1].get<double>();
    } else if (t.is_object() && t.contains("hz") && t.contains("v") && t["hz"].is_number() && t["v"].is_number()) {
      hz = t["hz"].get<double>();
      v = t["v"].get<double>();
    } else {
      throw Exit{kExitUsage, option + ": every direction must be [hz, v] or {\"hz\": …, \"v\": …}"};
    }
    targets.push_back({{"hz", from_unit(hz, unit)}, {"v", from_unit(v, unit)}});
  }
  return targets;
}

/// Grids above this many points are started only with --yes: at one to a
/// few seconds per reflectorless shot, 1000 points already take a quarter of
/// an hour to an hour of instrument time.
constexpr std::size_t kConfirmGridPoints = 1000;

/// A direction typed by the user (move, corner), checked in the user's unit
/// before anything is sent: Hz within a turn either way, V in face I.
/// A direction in face I, or in either face where `face_two` allows it (a move).
void check_direction(double hz, double v, AngleUnit unit, bool face_two = false) {
  const double turn = 2.0 * std::numbers::pi;
  if (auto bad = angle_out_of_range("hz", hz, unit, -turn, turn, false)) throw Exit{kExitUsage, *bad};
  if (auto bad = angle_out_of_range("v", v, unit, 0.0, face_two ? turn : std::numbers::pi, false,
                                    face_two ? " (face I: 0 is the zenith, half a turn the nadir; face II beyond it)"
                                             : " (face I: 0 is the zenith, half a turn the nadir; tachy measures in "
                                               "face I)")) {
    throw Exit{kExitUsage, *bad};
  }
}

/// The grid's size as scan.grid will plan it (core/scan_paths.cpp: columns
/// over the Hz span wrapped to a turn, rows over V, a millionth of a step of
/// tolerance at the ends). 64 bits wide, so that the count a 32-bit
/// controller prints for an absurd step is the true one up to 10¹².
std::uint64_t grid_points(double hz_span_rad, double v_span_rad, double step_rad) {
  const auto count = [step_rad](double span) { return std::floor(span / step_rad + 1e-6) + 1.0; };
  const double n = count(hz_span_rad) * count(v_span_rad);
  return n > 1e12 ? std::uint64_t{1'000'000'000'000} : static_cast<std::uint64_t>(n);
}

/// A grid the user may not have meant — across Hz = 0, or larger than a
/// quarter of an hour of shots — is refused unless confirmed (--wrap, --yes).
void check_grid(double hz_min, double hz_max, double v_min, double v_max, double step, AngleUnit unit, bool wrap,
                bool yes) {
  const double turn = 2.0 * std::numbers::pi;
  for (auto [name, value] : {std::pair{"--hz-min", hz_min}, std::pair{"--hz-max", hz_max}}) {
    if (auto bad = angle_out_of_range(name, value, unit, -turn, turn, false)) throw Exit{kExitUsage, *bad};
  }
  for (auto [name, value] : {std::pair{"--v-min", v_min}, std::pair{"--v-max", v_max}}) {
    if (auto bad = angle_out_of_range(name, value, unit, 0.0, std::numbers::pi, true, " (face I)")) {
      throw Exit{kExitUsage, *bad};
    }
  }
  if (v_min > v_max) throw Exit{kExitUsage, "--v-min must not exceed --v-max"};
  if (auto bad = angle_out_of_range("--step", step, unit, 0.0, turn, true)) throw Exit{kExitUsage, *bad};
  double hz_span = std::fmod(from_unit(hz_max, unit) - from_unit(hz_min, unit), turn);
  if (hz_span < 0.0) hz_span += turn;
  const std::uint64_t n = grid_points(hz_span, from_unit(v_max, unit) - from_unit(v_min, unit), from_unit(step, unit));
  if (hz_max < hz_min && !wrap) {
    throw Exit{kExitUsage,
               fmt::format("--hz-max {} is below --hz-min {}: the window would cross Hz = 0 and span {} ({} points); "
                           "give --wrap to scan across Hz = 0, or swap the two",
                           typed_angle_text(hz_max, unit), typed_angle_text(hz_min, unit),
                           short_angle_text(hz_span, unit), n)};
  }
  if (n > kConfirmGridPoints && !yes) {
    throw Exit{kExitUsage, fmt::format("the grid has {} points, each an EDM shot (about a second or more on an "
                                       "instrument); give --yes to start it, or a larger --step",
                                       n)};
  }
}

/// --pixel must lie on the camera's image, which instrument.info describes;
/// checked before the job starts so that a typo does not move the instrument.
void check_pixel(Session& session, const std::vector<double>& pixel) {
  const json info = session.call("instrument.info");
  const json camera = info.value("camera", json{});
  if (!camera.is_object()) throw Exit{kExitUsage, "--pixel: the instrument has no camera"};
  const double width = camera.value("width_px", 0.0);
  const double height = camera.value("height_px", 0.0);
  if (!(pixel[0] >= 0.0 && pixel[0] < width && pixel[1] >= 0.0 && pixel[1] < height)) {
    throw Exit{kExitUsage, fmt::format("--pixel {} {} lies outside the camera's {} x {} image (u in [0, {}), v in "
                                       "[0, {}))",
                                       pixel[0], pixel[1], width, height, width, height)};
  }
}

/// journal export: pages through journal.export (PROTOCOL.md §4.6) and
/// prints one CSV document (the header once) or one JSON array; with --json,
/// each page's result on its own line.
void export_journal(Session& session, const Global& g, const std::string& format, std::uint64_t from_id) {
  bool first_page = true;
  std::string json_items;
  std::optional<std::uint64_t> next = from_id;
  while (next) {
    const json page = session.call("journal.export", {{"format", format}, {"from_id", *next}});
    next.reset();
    if (page.contains("next_from_id") && page["next_from_id"].is_number_unsigned()) {
      next = page["next_from_id"].get<std::uint64_t>();
    }
    if (g.json_output) {
      fmt::print(*g.out, "{}\n", page.dump());
      continue;
    }
    std::string data = page.value("data", std::string{});
    if (format == "csv") {
      // Every page is a complete CSV document; keep the first header only.
      if (!first_page) {
        const auto header_end = data.find("\r\n");
        data.erase(0, header_end == std::string::npos ? data.size() : header_end + 2);
      }
      fmt::print(*g.out, "{}", data);
    } else if (data.size() >= 2) {
      // Every page is a JSON array; splice their elements into one array.
      const std::string items = data.substr(1, data.size() - 2);
      if (!items.empty()) json_items += (json_items.empty() ? "" : ",") + items;
    }
    first_page = false;
  }
  if (!g.json_output && format == "json") fmt::print(*g.out, "[{}]\n", json_items);
}

int run_command(const std::vector<std::string>& args, Global& g, std::ostream& out, std::ostream& err) {
  CLI::App cli{
      "tachyctl — drive a tachy controller (tachyd) from a terminal.\n"
      "Speaks tachyd's JSON-RPC 2.0 protocol (PROTOCOL.md). Angles are shown and entered in\n"
      "--unit (degrees by default; radians on the wire). With --json, prints exactly the\n"
      "JSON-RPC result. Exit codes: 0 ok, 1 the daemon answered an error, 2 usage/connection.",
      "tachyctl"};
  cli.add_option("--connect", g.connect, "daemon address HOST:PORT")->capture_default_str();
  cli.add_option("--token-file", g.token_file, "file holding the daemon's token (for non-loopback daemons)");
  cli.add_flag("--json", g.json_output, "print the raw JSON result");
  const std::map<std::string, AngleUnit> units{{"deg", AngleUnit::deg},
                                               {"gon", AngleUnit::gon},
                                               {"rad", AngleUnit::rad},
                                               {"dms", AngleUnit::dms}};
  cli.add_option("--unit", g.unit, "angle unit: deg, gon, rad, or dms (typed ddd.mmss, shown as d°mm'ss.s\")")
      ->transform(CLI::CheckedTransformer(units, CLI::ignore_case))
      ->default_str("deg");
  cli.add_option("--timeout", g.timeout_s, "seconds to wait for an answer")
      ->check(CLI::Range(0.001, 86400.0))
      ->capture_default_str();
  cli.require_subcommand(1);

  auto* ping = cli.add_subcommand("ping", "check that the daemon answers");
  auto* info = cli.add_subcommand("info", "instrument model, serial, firmware, capabilities");
  auto* status = cli.add_subcommand("status", "controller state, running job, control, clients");
  auto* angles = cli.add_subcommand("angles", "current Hz and V");
  auto* move = cli.add_subcommand("move", "turn to HZ V (in --unit)");
  double move_hz = 0.0;
  double move_v = 0.0;
  move->add_option("hz", move_hz, "horizontal angle")->required();
  move->add_option("v", move_v, "zenith angle (face I: 0 up … half a turn down; face II: beyond half a turn)")
      ->required();
  auto* measure = cli.add_subcommand("measure", "one EDM shot along the line of sight");
  std::string mode = "standard";
  measure->add_option("--mode", mode, "standard, fast, tracking or average")
      ->check(CLI::IsMember({"standard", "fast", "tracking", "average"}))
      ->capture_default_str();
  auto* laser = cli.add_subcommand("laser", "switch the laser pointer on|off");
  std::string laser_state;
  laser->add_option("state", laser_state, "on or off")->required()->check(CLI::IsMember({"on", "off"}));
  auto* stop = cli.add_subcommand("stop", "stop whatever runs and halt the motors");
  auto* watch = cli.add_subcommand("watch", "print events as they arrive (Ctrl-C ends)");
  std::vector<std::string> topics{"state", "progress", "measurements"};
  std::size_t watch_count = 0;
  double watch_rate = 10.0;
  watch->add_option("topics", topics, "angles, measurements, progress, state");
  watch->add_option("--count", watch_count, "stop after N events (0 = never)");
  watch->add_option("--rate", watch_rate, "angles events per second")->capture_default_str();

  auto* scan = cli.add_subcommand("scan", "scan jobs");
  scan->require_subcommand(1);
  bool no_wait = false;
  std::string scan_mode = "standard";
  scan->add_flag("--no-wait", no_wait, "print the job id instead of waiting for the result");
  // The same flags after the scan's own name, as on every other command.
  const auto add_job_flags = [&](CLI::App* command, bool& wait_flag, std::string& edm_mode) {
    command->add_flag("--no-wait", wait_flag, "print the job id instead of waiting for the result");
    command->add_option("--mode", edm_mode, "EDM mode: standard, fast, tracking or average")
        ->check(CLI::IsMember({"standard", "fast", "tracking", "average"}))
        ->capture_default_str();
  };
  auto* circle = scan->add_subcommand("circle", "circular corner scan around the current pointing (eqn. 6.2)");
  double radius = 0.0;
  std::size_t points = 40;
  std::optional<double> center_hz;
  std::optional<double> center_v;
  circle->add_option("--radius", radius, "radius of the circle (in --unit)")->required();
  circle->add_option("--points", points, "number of points")->capture_default_str();
  circle->add_option("--center-hz", center_hz, "centre Hz (default: current pointing)");
  circle->add_option("--center-v", center_v, "centre V (default: current pointing)");
  auto* scan_points = scan->add_subcommand("points", "measure a list of directions");
  std::string targets_source;
  bool tsp = false;
  scan_points->add_option("--targets", targets_source, "JSON array of [hz, v] (in --unit), or a file holding one")
      ->required();
  scan_points->add_flag("--tsp", tsp, "order by slew time (TSP) instead of the given order");
  auto* grid = scan->add_subcommand("grid", "surface scan of a Hz × V window");
  double hz_min = 0, hz_max = 0, v_min = 0, v_max = 0, step = 0;
  bool grid_wrap = false;
  bool grid_yes = false;
  grid->add_option("--hz-min", hz_min)->required();
  grid->add_option("--hz-max", hz_max)->required();
  grid->add_option("--v-min", v_min)->required();
  grid->add_option("--v-max", v_max)->required();
  grid->add_option("--step", step, "angular step (in --unit)")->required();
  grid->add_flag("--wrap", grid_wrap, "allow --hz-max below --hz-min: the window crosses Hz = 0");
  grid->add_flag("--yes", grid_yes, fmt::format("start a grid of more than {} points", kConfirmGridPoints));
  for (auto* command : {circle, scan_points, grid}) add_job_flags(command, no_wait, scan_mode);

  auto* corner = cli.add_subcommand("corner", "assisted corner measurement (thesis ch. 5) of the corner at HZ V");
  std::string corner_method;
  double corner_hz = 0.0;
  double corner_v = 0.0;
  std::string corner_face;
  std::vector<double> corner_pixel;
  bool corner_no_wait = false;
  corner->add_option("METHOD", corner_method,
                     "direct, nearby, support_point, support_line, support_plane, robust_line or robust_plane")
      ->required();
  corner->add_option("HZ", corner_hz, "direction of the corner (in --unit)")->required();
  corner->add_option("V", corner_v, "zenith angle of the corner (in --unit)")->required();
  corner->add_option("--face", corner_face,
                     "where the measurable face lies around the corner: lower_left, lower_right, upper_left, "
                     "upper_right (the support directions are chosen inside it)");
  std::string corner_support;
  corner->add_option("--support", corner_support,
                     "the support directions yourself instead of --face: a JSON array of [hz, v] (in --unit), or a "
                     "file holding one");
  corner->add_option("--pixel", corner_pixel, "U V: the corner as a pixel of the image captured at HZ V")
      ->expected(2);
  std::string corner_mode = "standard";
  add_job_flags(corner, corner_no_wait, corner_mode);
  auto* job = cli.add_subcommand("job", "job status, list, cancel, result");
  job->require_subcommand(1);
  std::uint64_t job_id = 0;
  auto* job_status = job->add_subcommand("status", "state of a job");
  job_status->add_option("job_id", job_id)->required();
  auto* job_list = job->add_subcommand("list", "every known job");
  auto* job_cancel = job->add_subcommand("cancel", "cancel a job");
  job_cancel->add_option("job_id", job_id)->required();
  auto* job_result = job->add_subcommand("result", "result of a job");
  job_result->add_option("job_id", job_id)->required();

  auto* journal = cli.add_subcommand("journal", "the measurement journal");
  journal->require_subcommand(1);
  auto* journal_list = journal->add_subcommand("list", "journalled measurements (one page)");
  std::uint64_t list_offset = 0;
  std::uint64_t list_limit = 1000;
  journal_list->add_option("--offset", list_offset, "index of the first record (0 = oldest)")->capture_default_str();
  journal_list->add_option("--limit", list_limit, "records to list, 1…1000")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{1000}))
      ->capture_default_str();
  auto* journal_export = journal->add_subcommand("export", "the journal as CSV or JSON on stdout (all pages)");
  std::string format = "csv";
  std::uint64_t from_id = 1;
  journal_export->add_option("--format", format, "csv or json")->check(CLI::IsMember({"csv", "json"}))->capture_default_str();
  journal_export->add_option("--from-id", from_id, "first record id to export")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();

  auto* call = cli.add_subcommand("call", "call any METHOD with PARAMS (a JSON object)");
  std::string method;
  std::string params_text = "{}";
  call->add_option("method", method)->required();
  call->add_option("params", params_text, "JSON object of named params");
  bool call_control = false;
  call->add_flag("--control", call_control,
                 "take control on this connection first (each tachyctl run is a connection of its own)");

  std::vector<GroupCommand> groups = add_registration_commands(cli);
  for (auto& command : add_calibrate_command(cli)) groups.push_back(std::move(command));
  for (auto& command : add_snapshot_command(cli)) groups.push_back(std::move(command));
  for (auto& command : add_faces_command(cli)) groups.push_back(std::move(command));

  try {
    // CLI11 wants argv; args excludes the program name.
    std::vector<const char*> argv{"tachyctl"};
    for (const auto& arg : args) argv.push_back(arg.c_str());
    cli.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return cli.exit(e, out, err) == 0 ? kExitOk : kExitUsage;
  }

  Session session(g);
  const auto u = [&](double value) { return from_unit(value, g.unit); };
  const auto reading = [&g](const json& r) { print_reading(*g.out, r, g.unit); };
  for (const auto& command : groups) {
    if (*command.app) return command.run(session, g);
  }
  if (*ping) {
    print_result(g, session.call("system.ping"));
  } else if (*info) {
    print_result(g, session.call("instrument.info"));
  } else if (*status) {
    print_result(g, session.call("system.status"));
  } else if (*angles) {
    print_as(g, session.call("instrument.angles"), reading);
  } else if (*move) {
    check_direction(move_hz, move_v, g.unit, true);
    session.take_control();
    print_as(g, session.call("instrument.move", {{"hz", u(move_hz)}, {"v", u(move_v)}}), reading);
  } else if (*measure) {
    session.take_control();
    print_as(g, session.call("instrument.measure", {{"mode", mode}}), reading);
  } else if (*laser) {
    session.take_control();
    print_result(g, session.call("instrument.laser", {{"on", laser_state == "on"}}));
  } else if (*stop) {
    print_result(g, session.call("instrument.stop"));
  } else if (*watch) {
    session.call("events.subscribe", {{"topics", topics}, {"rate_hz", watch_rate}});
    for (std::size_t n = 0; watch_count == 0 || n < watch_count;) {
      auto event = session.client().next_event(1s);
      if (!event) {
        if (!session.client().connected()) throw Exit{kExitUsage, "the daemon closed the connection"};
        continue;
      }
      ++n;
      if (g.json_output) {
        fmt::print(out, "{}\n", event->dump());
      } else if (event->value("method", std::string{}) == "event.angles") {
        const json params = event->value("params", json::object());
        fmt::print(out, "angles hz {}  v {}\n", angle_text(params.value("hz", json{}), g.unit),
                   angle_text(params.value("v", json{}), g.unit));
      } else {
        fmt::print(out, "{} {}\n", event->value("method", std::string{}), event->value("params", json{}).dump());
      }
      out.flush();
    }
  } else if (*circle) {
    if (auto bad = angle_out_of_range("--radius", radius, g.unit, 0.0, std::numbers::pi / 4, true)) {
      throw Exit{kExitUsage, *bad};
    }
    json params = {{"radius_rad", u(radius)}, {"points", points}, {"mode", scan_mode}};
    if (center_hz) params["center_hz"] = u(*center_hz);
    if (center_v) params["center_v"] = u(*center_v);
    return run_job(session, g, "scan.circle", params, !no_wait);
  } else if (*scan_points) {
    const json params = {{"targets", read_targets(targets_source, g.unit)},
                         {"order", tsp ? "tsp" : "given"},
                         {"mode", scan_mode}};
    return run_job(session, g, "scan.points", params, !no_wait);
  } else if (*grid) {
    check_grid(hz_min, hz_max, v_min, v_max, step, g.unit, grid_wrap, grid_yes);
    const json params = {{"hz_min", u(hz_min)}, {"hz_max", u(hz_max)}, {"v_min", u(v_min)},
                         {"v_max", u(v_max)},   {"step_rad", u(step)}, {"mode", scan_mode}};
    return run_job(session, g, "scan.grid", params, !no_wait);
  } else if (*corner) {
    check_direction(corner_hz, corner_v, g.unit);
    json target = {{"hz", u(corner_hz)}, {"v", u(corner_v)}};
    if (!corner_pixel.empty()) {
      check_pixel(session, corner_pixel);
      target["pixel"] = corner_pixel;
    }
    json params = {{"method", corner_method}, {"target", target}, {"mode", corner_mode}};
    if (!corner_face.empty()) params["face"] = corner_face;
    if (!corner_support.empty()) params["support"] = read_targets(corner_support, g.unit, "--support");
    return run_job(session, g, "corner.measure", params, !corner_no_wait, print_corner);
  } else if (*job_status) {
    print_result(g, session.call("job.status", {{"job_id", job_id}}));
  } else if (*job_list) {
    print_as(g, session.call("job.list"), [&g](const json& r) {
      for (const auto& j : r.value("jobs", json::array())) {
        fmt::print(*g.out, "job {} {} {}: {}/{}\n", j.value("job_id", 0ULL), j.value("kind", std::string{}),
                   j.value("state", std::string{}), j.value("step", 0ULL), j.value("total", 0ULL));
      }
    });
  } else if (*job_cancel) {
    session.take_control();
    print_result(g, session.call("job.cancel", {{"job_id", job_id}}));
  } else if (*job_result) {
    print_as(g, tachyctl::job_result(session, job_id), [&g](const json& r) {
      if (r.contains("points")) {
        print_points(*g.out, r["points"], g.unit);
      } else {
        print_object(*g.out, r);
      }
    });
  } else if (*journal_list) {
    print_result(g, session.call("journal.list", {{"offset", list_offset}, {"limit", list_limit}}));
  } else if (*journal_export) {
    export_journal(session, g, format, from_id);
  } else if (*call) {
    const json params = json::parse(params_text, nullptr, false);
    if (params.is_discarded() || !params.is_object()) throw Exit{kExitUsage, "params: expected a JSON object"};
    if (call_control) session.take_control();
    const json r = session.call(method, params);
    fmt::print(out, "{}\n", g.json_output ? r.dump() : r.dump(2));
  }
  return kExitOk;
}

}  // namespace

int run(const std::vector<std::string>& args, std::ostream& out, std::ostream& err, bool progress_bar) {
  Global g;
  g.out = &out;
  g.err = &err;
  g.progress_bar = progress_bar;
  try {
    return run_command(args, g, out, err);
  } catch (const Exit& exit) {
    fmt::print(err, "tachyctl: {}\n", exit.message);
    return exit.code;
  } catch (const std::exception& error) {
    // A reply of an unexpected shape (json type errors) must not abort.
    fmt::print(err, "tachyctl: unexpected reply: {}\n", error.what());
    return kExitRpcError;
  }
}

}  // namespace tachyctl
