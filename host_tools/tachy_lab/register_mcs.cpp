// SPDX-License-Identifier: Apache-2.0
// tachy-lab register-mcs: the registration Monte-Carlo study of thesis 6.2
// (Tables 6.1–6.3) on tachy's simulated instrument, with the very procedures
// the device runs (core/registration_procedure.hpp) driven in a synchronous
// loop over SimInstrument (instant mode: the same beam, noise and servo model
// the daemon uses; instrument time from its virtual clock).
//
// Sets: initialisation {p, c} × as-built {d00, d15, d30, dcu} × noise {n0, n1}.
// Test k of every set uses the same random room and station
// (sim_hal make_room_spec(splitmix64(seed ^ k))): the detailed mesh of the
// variant is simulated, the simplified CAD mesh is given to the algorithm.
//   p: the simulated user aims exactly at three visible CAD room corners (the
//      thesis' idealised targeting) and measures them; eqn. 6.1 on the pairs.
//   c: the user aims at a visible ceiling corner; a circle scan (eqn. 6.2,
//      40 points, radius ≈ 0.35 m at the corner's distance) and §6.1.3,
//      matched to the CAD corner picked by vertex.
// Then the refinement (30 samples, Tukey ICP). Errors e_t, e_r (eqn. 6.12) are
// RMS over all tests of a set; a test whose initialisation fails counts as a
// failure (init_success_rate) and is left out of the RMS, reported as such.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <boost/asio/io_context.hpp>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "lab_command.hpp"
#include "study_runner.hpp"
#include "tachy/core/registration_procedure.hpp"
#include "tachy/geometry/angles.hpp"
#include "tachy/sim/instrument_profile.hpp"
#include "tachy/sim/noise_model.hpp"
#include "tachy/sim/scene_raycaster.hpp"
#include "tachy/sim/scenes/manhattan_room.hpp"
#include "tachy/sim/sim_instrument.hpp"

namespace tachy::lab {
namespace {

using Eigen::Vector3d;
using sim::scenes::AsBuilt;

constexpr std::array<AsBuilt, 4> kVariants{AsBuilt::d00, AsBuilt::d15, AsBuilt::d30, AsBuilt::dcu};
constexpr std::array<const char*, 2> kInits{"p", "c"};
constexpr std::array<const char*, 2> kNoise{"n0", "n1"};
constexpr double kSuccessTranslation_m = 0.05;  // issue #9: success = e_t < 5 cm after initialisation
constexpr double kCornerFootprint_m = 0.35;
constexpr std::size_t kMaxTests = 100000;
constexpr std::size_t kCornerAttempts = 2;

struct Options {
  std::size_t tests = 130;
  std::uint64_t seed = 1;
  bool json = false;
  std::string shard = "1/1";
  int threads = 2;
  std::size_t samples = 30;
  std::string dof = "6dof";
};

struct TestOutcome {
  bool has_init = false;  ///< the initialisation produced a pose
  bool init_ok = false;   ///< … and it is within kSuccessTranslation_m
  bool icp_ok = false;
  std::string failure;
  core::PoseError init{}, icp{};
  double instrument_time_s = 0.0;
  std::size_t corner_retries = 0;  ///< scans that found no corner before the one used
};


template <class T, class Start>
hal::Result<T> wait_for(boost::asio::io_context& io, Start&& start) {
  std::optional<hal::Result<T>> out;
  start([&out](hal::Result<T> r) { out.emplace(std::move(r)); });
  io.restart();
  io.run();
  if (!out) throw std::logic_error("simulator did not complete an operation");
  return std::move(*out);
}

/// Move and shoot; nullopt for no target, an exception for anything else.
std::optional<core::MeasuredPoint> shoot(sim::SimInstrument& inst, boost::asio::io_context& io,
                                         const core::Direction& d) {
  const hal::Timeout timeout{std::chrono::seconds(60)};
  auto moved = wait_for<hal::MoveResult>(
      io, [&](auto h) { inst.async_move_to(d.hz_rad, d.v_rad, timeout, std::move(h)); });
  if (!moved) throw std::runtime_error("move failed: " + moved.error().message);
  auto shot = wait_for<hal::Measurement>(
      io, [&](auto h) { inst.async_measure(hal::EdmMode::standard, timeout, std::move(h)); });
  if (!shot) {
    if (shot.error().code == hal::ErrorCode::no_target) return std::nullopt;
    throw std::runtime_error("measure failed: " + shot.error().message);
  }
  return core::measured_point(shot->hz_rad, shot->v_rad, shot->distance_m);
}

/// True when the straight line from the station to p meets no CAD surface
/// before p (the user can see the corner).
bool visible(const core::CadModel& cad, const Vector3d& from, const Vector3d& p) {
  const Vector3d towards = p - from;
  const Vector3d inside = p - 0.02 * towards.normalized();  // stop short of the corner itself
  return !cad.bvh().occluded(geometry::make_segment_ray(from, inside));
}

TestOutcome run_test(const Options& opt, std::size_t set_init, AsBuilt variant, std::size_t noise, std::size_t test,
                     boost::asio::io_context& io) {
  TestOutcome out;
  const auto spec = sim::scenes::make_room_spec(mix_seed(opt.seed, test));
  auto scene = std::make_shared<const sim::Scene>(sim::scenes::make_room_scene(spec, variant));
  auto cad_built = core::CadModel::build(*scene->cad_mesh, "room CAD");
  const auto cad = std::get<std::shared_ptr<const core::CadModel>>(cad_built);
  const sim::InstrumentProfile profile = sim::builtin_profile(noise == 0 ? "ideal" : "thesis-mcs");
  sim::SimOptions so;
  so.seed = mix_seed(mix_seed(opt.seed, 77 + set_init * 8 + static_cast<std::size_t>(variant) * 2 + noise), test);
  sim::SimInstrument inst(io.get_executor(), scene, profile, so);
  const Eigen::Isometry3d T_true = sim::world_from_instrument(inst.true_station());
  const Vector3d station = T_true.translation();
  const auto t0 = inst.clock().now();
  const auto dof = core::pose_dof_from_string(opt.dof).value_or(core::PoseDof::k6);

  // The room's corners the user can see, ceiling first, in a seeded order.
  std::vector<Vector3d> ceiling, floor;
  for (const auto& c : scene->corners) {
    if (c.name.rfind("corner_", 0) != 0 || !visible(*cad, station, c.p_world)) continue;
    (c.name.find("ceiling") != std::string::npos ? ceiling : floor).push_back(c.p_world);
  }
  std::mt19937_64 rng(mix_seed(opt.seed, 5000 + test));
  std::shuffle(ceiling.begin(), ceiling.end(), rng);
  std::shuffle(floor.begin(), floor.end(), rng);

  Eigen::Isometry3d T_init;
  core::Direction pointing{};
  if (set_init == 0) {
    std::vector<Vector3d> targets = ceiling;
    targets.insert(targets.end(), floor.begin(), floor.end());
    if (targets.size() < 3) {
      out.failure = "fewer than three visible corners";
      return out;
    }
    targets.resize(3);
    std::vector<Vector3d> measured, cad_points;
    for (const auto& p : targets) {
      pointing = core::direction_to(T_true, p);
      const auto shot = shoot(inst, io, pointing);
      if (!shot) continue;
      measured.push_back(shot->p_instrument);
      cad_points.push_back(p);
    }
    auto pose = core::pose_from_point_pairs(measured, cad_points, dof);
    if (auto* e = std::get_if<core::RegistrationError>(&pose)) {
      out.failure = e->code;
      return out;
    }
    T_init = std::get<core::PoseEstimate>(pose).T_cad_instrument;
  } else {
    if (ceiling.empty()) {
      out.failure = "no visible ceiling corner";
      return out;
    }
    // A user whose scan found no corner (not_a_corner: a pillar hid one of
    // its walls) tries the next visible ceiling corner, at most kCornerAttempts.
    std::optional<core::CornerRegistration> registered;
    for (std::size_t attempt = 0; attempt < std::min(kCornerAttempts, ceiling.size()) && !registered; ++attempt) {
      const Vector3d corner = ceiling[attempt];
      core::CornerRegistrationOptions co;
      co.dof = dof;
      co.radius_rad = std::clamp(kCornerFootprint_m / (corner - station).norm(), 0.02, 0.15);
      auto created =
          core::CornerRegistrationProcedure::create(cad, core::CornerByVertex{corner}, core::direction_to(T_true, corner), co);
      if (auto* e = std::get_if<core::RegistrationError>(&created)) {
        out.failure = e->code;
        return out;
      }
      auto& procedure = std::get<core::CornerRegistrationProcedure>(created);
      while (auto d = procedure.next()) {
        pointing = *d;
        procedure.record(shoot(inst, io, *d));
      }
      auto result = procedure.finish();
      if (auto* e = std::get_if<core::RegistrationError>(&result)) {
        out.failure = e->code;
        if (e->code != "not_a_corner") return out;
        ++out.corner_retries;
        continue;
      }
      registered = std::get<core::CornerRegistration>(result);
      out.failure.clear();
    }
    if (!registered) return out;
    T_init = registered->pose.T_cad_instrument;
  }
  out.init = core::pose_error(T_true, T_init);
  out.has_init = true;
  out.init_ok = out.init.translation_m < kSuccessTranslation_m;

  core::RefineProcedureOptions ro;
  ro.sampling.samples = opt.samples;
  ro.sampling.seed = mix_seed(opt.seed, 9000 + test);
  ro.icp.dof = dof;
  auto refine = core::RefineProcedure::create(cad, T_init, pointing, profile.servo, ro);
  if (auto* e = std::get_if<core::RegistrationError>(&refine)) {
    out.failure = "refine: " + e->code;
    return out;
  }
  auto& rp = std::get<core::RefineProcedure>(refine);
  while (auto d = rp.next()) rp.record(shoot(inst, io, *d));
  auto fine = rp.finish();
  out.instrument_time_s = std::chrono::duration<double>(inst.clock().now() - t0).count();
  if (auto* e = std::get_if<core::RegistrationError>(&fine)) {
    out.failure = "icp: " + e->code;
    return out;
  }
  out.icp = core::pose_error(T_true, std::get<core::RefineRegistration>(fine).icp.T_cad_instrument);
  out.icp_ok = true;
  return out;
}

struct Item {
  std::size_t init, variant, noise, test;
};

double rms(const std::vector<double>& v) {
  if (v.empty()) return 0.0;
  double s = 0.0;
  for (const double x : v) s += x * x;
  return std::sqrt(s / static_cast<double>(v.size()));
}

int run(const Options& opt) {
  const auto start = std::chrono::steady_clock::now();
  const Shard shard = parse_shard(opt.shard);
  std::vector<Item> items;
  std::size_t k = 0;
  for (std::size_t init = 0; init < 2; ++init) {
    for (std::size_t v = 0; v < kVariants.size(); ++v) {
      for (std::size_t noise = 0; noise < 2; ++noise) {
        for (std::size_t t = 0; t < opt.tests; ++t, ++k) {
          if (shard.contains(k)) items.push_back({init, v, noise, t});
        }
      }
    }
  }
  std::vector<TestOutcome> results(items.size());
  const std::size_t workers = static_cast<std::size_t>(std::max(1, opt.threads));
  run_on_workers(opt.threads, [&](std::size_t w, std::size_t n) {
    boost::asio::io_context io;
    for (std::size_t i = w; i < items.size(); i += n) {
      const Item& it = items[i];
      results[i] = run_test(opt, it.init, kVariants[it.variant], it.noise, it.test, io);
    }
  });

  nlohmann::json sets = nlohmann::json::array();
  for (std::size_t init = 0; init < 2; ++init) {
    for (std::size_t v = 0; v < kVariants.size(); ++v) {
      for (std::size_t noise = 0; noise < 2; ++noise) {
        std::vector<double> et_i, er_i, et_c, er_c, time_s;
        std::size_t tests = 0, success = 0, icp_failures = 0, retries = 0;
        std::map<std::string, std::size_t> failures;
        for (std::size_t i = 0; i < items.size(); ++i) {
          const Item& it = items[i];
          if (it.init != init || it.variant != v || it.noise != noise) continue;
          const TestOutcome& r = results[i];
          ++tests;
          retries += r.corner_retries;
          if (!r.failure.empty()) ++failures[r.failure];
          if (r.init_ok) ++success;
          if (r.has_init) {
            et_i.push_back(r.init.translation_m);
            er_i.push_back(r.init.rotation_rad);
          }
          if (r.icp_ok) {
            et_c.push_back(r.icp.translation_m);
            er_c.push_back(r.icp.rotation_rad);
            time_s.push_back(r.instrument_time_s);
          } else {
            ++icp_failures;
          }
        }
        double mean_time = 0.0;
        for (const double t : time_s) mean_time += t / static_cast<double>(time_s.size());
        const std::string label =
            fmt::format("{}_{}_{}", kInits[init], sim::scenes::as_built_label(kVariants[v]), kNoise[noise]);
        sets.push_back({{"label", label},
                        {"init", kInits[init]},
                        {"asbuilt", std::string(sim::scenes::as_built_label(kVariants[v]))},
                        {"noise", kNoise[noise]},
                        {"tests", tests},
                        {"init_success_rate", tests ? static_cast<double>(success) / static_cast<double>(tests) : 0.0},
                        {"e_t_init_m", rms(et_i)},
                        {"e_r_init_rad", rms(er_i)},
                        {"e_t_icp_m", rms(et_c)},
                        {"e_r_icp_rad", rms(er_c)},
                        {"max_e_t_icp_m", et_c.empty() ? 0.0 : *std::max_element(et_c.begin(), et_c.end())},
                        {"icp_tests", et_c.size()},
                        {"icp_failures", icp_failures},
                        {"failures", failures},
                        {"corner_retries", retries},
                        {"instrument_time_s_mean", mean_time}});
      }
    }
  }
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (opt.json) {
    std::printf("%s\n", nlohmann::json({{"sets", sets},
                                        {"wall_s", wall_s},
                                        {"seed", opt.seed},
                                        {"shard", opt.shard},
                                        {"samples", opt.samples},
                                        {"dof", opt.dof}})
                            .dump()
                            .c_str());
    return 0;
  }
  std::printf("tachy-lab register-mcs: %zu test(s) per set (shard %zu/%zu), seed %llu, %s, %zu samples, %.1f s wall on %zu thread(s)\n",
              opt.tests, shard.index, shard.count, static_cast<unsigned long long>(opt.seed), opt.dof.c_str(), opt.samples,
              wall_s, workers);
  std::printf("%-10s %5s %8s %11s %11s %11s %11s %11s %8s\n", "set", "tests", "success", "e_t init", "e_r init",
              "e_t ICP", "e_r ICP", "max e_t ICP", "time s");
  for (const auto& s : sets) {
    std::printf("%-10s %5zu %7.1f%% %11.3e %11.3e %11.3e %11.3e %11.3e %8.1f\n", s["label"].get<std::string>().c_str(),
                s["tests"].get<std::size_t>(), 100.0 * s["init_success_rate"].get<double>(), s["e_t_init_m"].get<double>(),
                s["e_r_init_rad"].get<double>(), s["e_t_icp_m"].get<double>(), s["e_r_icp_rad"].get<double>(),
                s["max_e_t_icp_m"].get<double>(), s["instrument_time_s_mean"].get<double>());
    if (!s["failures"].empty()) std::printf("           failures: %s\n", s["failures"].dump().c_str());
  }
  return 0;
}

const LabCommandRegistration kRegisterMcs{LabCommand{
    "register-mcs",
    "registration Monte-Carlo study of thesis 6.2 (Table 6.3): init p/c x as-built d00/d15/d30/dcu x noise n0/n1",
    [](CLI::App& sub) -> LabRun {
      auto opt = std::make_shared<Options>();
      sub.add_option("--tests", opt->tests, "tests per set (thesis: 130)")->check(CLI::Range(std::size_t{1}, kMaxTests));
      sub.add_option("--seed", opt->seed, "seed of rooms, stations, noise and sample picks");
      sub.add_flag("--json", opt->json, "print the result as one JSON object");
      sub.add_option("--shard", opt->shard, "run the deterministic slice i of n of all tests (e.g. 2/4)");
      sub.add_option("--threads", opt->threads, "worker threads, each with its own simulator")->check(CLI::Range(1, 64));
      sub.add_option("--samples", opt->samples, "refinement samples per test (issue default 30)")
          ->check(CLI::Range(std::size_t{6}, core::kMaxRefineSamples));
      sub.add_option("--dof", opt->dof, "pose parameters: 6dof (thesis) or 4dof (levelled, thesis 7.1)")
          ->check(CLI::IsMember({"6dof", "4dof"}));
      return [opt] { return run(*opt); };
    }}};

}  // namespace
}  // namespace tachy::lab
