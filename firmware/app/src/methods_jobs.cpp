// SPDX-License-Identifier: Apache-2.0
// scan.* (jobs that measure a path of directions) and job.* (their bookkeeping).
#include <algorithm>
#include <array>
#include <boost/asio/awaitable.hpp>
#include <fmt/core.h>

#include "tachy/app/job_result_schema.hpp"
#include "tachy/app/journal_file.hpp"
#include "tachy/app/methods.hpp"
#include "tachy/app/protocol_shapes.hpp"
#include "tachy/app/scan_result.hpp"
#include "tachy/app/session.hpp"
#include "tachy/core/scan_paths.hpp"
#include "tachy/core/tsp.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/protocol/json_schema.hpp"
#include "tachy/protocol/params.hpp"

namespace tachy::app {

namespace asio = boost::asio;
using geometry::kPi;
using geometry::kTwoPi;
using protocol::AppError;
using protocol::Outcome;
using protocol::ParamReader;
namespace s = protocol::schema;
using protocol::RpcError;
using protocol::RpcFailure;

namespace {

constexpr std::array<std::string_view, 2> kOrders{"given", "tsp"};
/// job.result pages a scan's points: a 10 000-point scan's result (≈ 4 MB)
/// would not fit the connection's 4 MiB output queue in one answer.
constexpr std::int64_t kDefaultResultPoints = 1000;
constexpr std::int64_t kMaxResultPoints = 10'000;
/// A page's points stay under an eighth of the output queue, as journal.export's.
constexpr std::size_t kMaxResultPageBytes = std::size_t{512} << 10;

/// `result` with its points (a `points` array, or the compact points of a
/// scan, scan_result.hpp) cut to [offset, offset + limit) and at most
/// kMaxResultPageBytes of them, plus points_total, points_offset and, when
/// more follow, next_offset. Results without points come back whole.
std::variant<nlohmann::json, RpcFailure> result_page(const nlohmann::json& result, std::size_t offset,
                                                     std::size_t limit, const MeasurementLookup& lookup) {
  const auto points = result.find("points");
  const bool plain = points != result.end() && points->is_array();
  const std::optional<std::size_t> compact = compact_point_count(result);
  if (!plain && !compact) {
    if (offset != 0) return protocol::invalid_param("offset", "this job's result has no points to page");
    return result;
  }
  const std::size_t total = plain ? points->size() : *compact;
  if (offset > total) return protocol::invalid_param("offset", fmt::format("the result has {} points", total));
  nlohmann::json out = nlohmann::json::object();
  for (auto it = result.begin(); it != result.end(); ++it) {
    if (it.key() != "points" && it.key() != "point_refs" && it.key() != "misses") out[it.key()] = it.value();
  }
  nlohmann::json page = nlohmann::json::array();
  std::size_t bytes = 0;
  std::size_t next = offset;
  for (; next < total && page.size() < limit; ++next) {
    nlohmann::json point = plain ? (*points)[next] : compact_point(result, next, lookup);
    const std::size_t size = point.dump().size() + 1;
    if (!page.empty() && bytes + size > kMaxResultPageBytes) break;
    bytes += size;
    page.push_back(std::move(point));
  }
  out["points"] = std::move(page);
  out["points_total"] = total;
  out["points_offset"] = offset;
  if (next < total) out["next_offset"] = next;
  return out;
}

RpcFailure path_failure(const core::PathError& error) {
  return RpcFailure::rpc(RpcError::invalid_params, "params." + error.field + ": " + error.message,
                         {{"errors", {{{"field", "params." + error.field}, {"reason", error.message}}}}});
}

/// The pointing a scan starts from: the last known one, or a fresh reading.
asio::awaitable<std::variant<core::Direction, RpcFailure>> current_pointing(Controller& controller) {
  if (auto last = controller.last_pointing()) co_return *last;
  auto reading = co_await controller.angles();
  if (auto* failure = std::get_if<RpcFailure>(&reading)) co_return std::move(*failure);
  const auto& a = std::get<hal::Angles>(reading);
  co_return core::Direction{a.hz_rad, a.v_rad};
}

core::JobId read_job_id(ParamReader& p) {
  return static_cast<core::JobId>(p.integer("job_id", 1, std::numeric_limits<std::int64_t>::max()));
}

std::variant<const core::JobRecord*, RpcFailure> find_job(const Controller& controller, core::JobId id) {
  const auto* job = controller.jobs().find(id);
  if (job == nullptr) {
    return RpcFailure::app(AppError::not_found, fmt::format("no job {} (finished jobs are kept for the last {})", id,
                                                            core::JobTable::kMaxFinishedJobs));
  }
  return job;
}

nlohmann::json job_id_params() { return s::object({{"job_id", s::integer_from(1)}}); }

}  // namespace

void register_job_methods(MethodTable& methods, Services& services) {
  auto& controller = services.controller;

  methods.add({"scan.circle",
               "circular corner scan (thesis eqn. 6.2) {radius_rad, points, center_hz?, center_v?, mode?} → {job_id}",
               true, true},
              {s::object({{"radius_rad", s::number()}, {"points", s::integer_in(3, core::kMaxScanPoints)}},
                         {{"center_hz", optional_param(s::number_in(-kTwoPi, kTwoPi))},
                          {"center_v", optional_param(s::number_in(0.0, kPi))},
                          {"mode", optional_param(edm_mode_schema())}}),
               s::ref(shape::kJobTicket)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const double radius = p.number("radius_rad");
                const auto points = p.integer("points", 3, static_cast<std::int64_t>(core::kMaxScanPoints));
                const auto center_hz = p.optional_number_in("center_hz", -kTwoPi, kTwoPi);
                const auto center_v = p.optional_number_in("center_v", 0.0, kPi);
                const hal::EdmMode mode = read_edm_mode(p, "mode");
                if (auto failure = p.finish()) co_return *failure;
                // Checked now against the pointing known now, so that a bad
                // radius or a circle over the zenith is refused before the job
                // is queued; the job takes its centre afresh when it starts.
                core::Direction center{center_hz.value_or(0.0), center_v.value_or(0.0)};
                if (!center_hz || !center_v) {
                  auto here = co_await current_pointing(controller);
                  if (auto* failure = std::get_if<RpcFailure>(&here)) co_return std::move(*failure);
                  const auto& d = std::get<core::Direction>(here);
                  if (!center_hz) center.hz_rad = d.hz_rad;
                  if (!center_v) center.v_rad = d.v_rad;
                }
                auto path = core::circle_scan_path(center, radius, static_cast<std::size_t>(points));
                if (auto* error = std::get_if<core::PathError>(&path)) co_return path_failure(*error);
                CircleScan scan{radius, static_cast<std::size_t>(points), center_hz, center_v, mode};
                co_return to_outcome(controller.submit_job("scan.circle", params, scan.points,
                                                           circle_scan_job_body(scan)),
                                     job_ticket_json);
              });

  methods.add({"scan.points",
               "measure {targets: [{hz, v}, …], order: given|tsp, mode?}; tsp orders by slew time → {job_id}", true,
               true},
              {s::object({{"targets", s::array(s::object({{"hz", s::number_in(-kTwoPi, kTwoPi)},
                                                          {"v", s::number_in(1e-6, kPi - 1e-6)}}))}},
                         {{"order", optional_param(s::one_of_strings({"given", "tsp"}))},
                          {"mode", optional_param(edm_mode_schema())}}),
               s::ref(shape::kJobTicket)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                auto targets = p.object_array("targets", 1, core::kMaxScanPoints);
                std::vector<core::Direction> path;
                path.reserve(targets.size());
                for (auto& t : targets) {
                  const double hz = t.number_in("hz", -kTwoPi, kTwoPi);
                  const double v = t.number_in("v", 1e-6, kPi - 1e-6);
                  path.push_back({geometry::wrap_two_pi(hz), v});
                }
                const std::string order = p.optional_enumeration("order", kOrders).value_or("given");
                const hal::EdmMode mode = read_edm_mode(p, "mode");
                if (auto failure = p.finish()) co_return *failure;
                nlohmann::json extra = {{"order", order}};
                if (order == "tsp" && path.size() >= 2) {
                  auto here = co_await current_pointing(controller);
                  const core::Direction start =
                      std::holds_alternative<core::Direction>(here) ? std::get<core::Direction>(here) : path.front();
                  const auto costs = core::pointing_cost_matrix(start, path, controller.servo());
                  const core::TspResult tsp = core::solve_tsp(costs);
                  std::vector<core::Direction> ordered;
                  ordered.reserve(path.size());
                  for (const auto index : tsp.order) ordered.push_back(path[index]);
                  path = std::move(ordered);
                  extra["target_order"] = tsp.order;
                  extra["planned_slew_s"] = tsp.cost;
                  extra["given_order_slew_s"] = tsp.given_order_cost;
                }
                co_return to_outcome(controller.submit_scan("scan.points", params,
                                                            ScanPlan{std::move(path), mode, extra}),
                                     job_ticket_json);
              });

  methods.add({"scan.grid", "surface scan {hz_min, hz_max, v_min, v_max, step_rad, mode?}, serpentine rows → {job_id}",
               true, true},
              {s::object({{"hz_min", s::number_in(-kTwoPi, kTwoPi)},
                          {"hz_max", s::number_in(-kTwoPi, kTwoPi)},
                          {"v_min", s::number_in(0.0, kPi)},
                          {"v_max", s::number_in(0.0, kPi)},
                          {"step_rad", s::number()}},
                         {{"mode", optional_param(edm_mode_schema())}}),
               s::ref(shape::kJobTicket)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const double hz_min = p.number_in("hz_min", -kTwoPi, kTwoPi);
                const double hz_max = p.number_in("hz_max", -kTwoPi, kTwoPi);
                const double v_min = p.number_in("v_min", 0.0, kPi);
                const double v_max = p.number_in("v_max", 0.0, kPi);
                const double step = p.number("step_rad");
                const hal::EdmMode mode = read_edm_mode(p, "mode");
                if (auto failure = p.finish()) co_return *failure;
                auto path = core::grid_scan_path(geometry::wrap_two_pi(hz_min), geometry::wrap_two_pi(hz_max),
                                                 v_min, v_max, step);
                if (auto* error = std::get_if<core::PathError>(&path)) co_return path_failure(*error);
                co_return to_outcome(controller.submit_scan("scan.grid", params,
                                                            ScanPlan{std::get<std::vector<core::Direction>>(
                                                                         std::move(path)),
                                                                     mode, nlohmann::json::object()}),
                                     job_ticket_json);
              });

  methods.add({"job.status", "state and progress of a job {job_id}", false, true, true, /*never_waits=*/true},
              {job_id_params(), s::ref(shape::kJobStatus)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const auto id = read_job_id(p);
                if (auto failure = p.finish()) co_return *failure;
                auto job = find_job(controller, id);
                if (auto* failure = std::get_if<RpcFailure>(&job)) co_return std::move(*failure);
                co_return core::job_status_json(*std::get<const core::JobRecord*>(job));
              });
  methods.add({"job.list", "every known job with its state, oldest first", false, true, true, /*never_waits=*/true},
              {s::no_params(), s::object({{"jobs", s::array(s::ref(shape::kJobStatus))}})},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                if (auto failure = p.finish()) co_return *failure;
                nlohmann::json jobs = nlohmann::json::array();
                for (const auto* job : controller.jobs().list()) jobs.push_back(core::job_status_json(*job));
                co_return nlohmann::json{{"jobs", std::move(jobs)}};
              });
  methods.add({"job.cancel", "cancel a queued or running job {job_id}", true, true, true},
              {job_id_params(), s::ref(shape::kJobStatus)},
              [&controller](const nlohmann::json& params, Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const auto id = read_job_id(p);
                if (auto failure = p.finish()) co_return *failure;
                co_return to_outcome(controller.cancel_job(id),
                                     [](const core::JobRecord* job) { return core::job_status_json(*job); });
              });
  methods.add({"job.result",
               "the result of a finished job {job_id, offset?, limit?: points per page, default 1000} (partial if "
               "failed or cancelled; a scan's points paged, next_offset continues)",
               false, true},
              {s::object({{"job_id", s::integer_from(1)}},
                         {{"offset", optional_param(s::integer_in(0, kMaxResultPoints))},
                          {"limit", optional_param(s::integer_in(1, kMaxResultPoints))}}),
               job_result_schema()},
              [&controller, &journal = services.journal](const nlohmann::json& params,
                                                         Session&) -> asio::awaitable<Outcome> {
                ParamReader p{params};
                const auto id = read_job_id(p);
                const auto offset = p.optional_integer("offset", 0, kMaxResultPoints).value_or(0);
                const auto limit = p.optional_integer("limit", 1, kMaxResultPoints).value_or(kDefaultResultPoints);
                if (auto failure = p.finish()) co_return *failure;
                auto found = find_job(controller, id);
                if (auto* failure = std::get_if<RpcFailure>(&found)) co_return std::move(*failure);
                const auto* job = std::get<const core::JobRecord*>(found);
                if (!job->result) {
                  co_return RpcFailure::app(AppError::not_ready,
                                            fmt::format("job {} is {}; its result exists once it ends", id,
                                                        core::to_string(job->state)));
                }
                const MeasurementLookup lookup = [&](std::uint64_t measurement_id) -> std::optional<nlohmann::json> {
                  const auto& records = journal.records();
                  const auto it = std::lower_bound(
                      records.begin(), records.end(), measurement_id,
                      [](const core::JournalRecord& r, std::uint64_t wanted) { return r.id < wanted; });
                  if (it == records.end() || it->id != measurement_id) return std::nullopt;
                  return measurement_json(*it);
                };
                auto paged = result_page(*job->result, static_cast<std::size_t>(offset), static_cast<std::size_t>(limit),
                                         lookup);
                if (auto* failure = std::get_if<RpcFailure>(&paged)) co_return std::move(*failure);
                nlohmann::json out = std::get<nlohmann::json>(std::move(paged));
                out["job_id"] = job->id;
                out["kind"] = job->kind;
                out["state"] = core::to_string(job->state);
                if (job->error_code) out["error"] = {{"code", *job->error_code}, {"message", job->error_message}};
                co_return out;
              });
}

}  // namespace tachy::app
