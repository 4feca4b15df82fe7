// SPDX-License-Identifier: Apache-2.0
// BVH ray queries: rays per second against brute force measured in the same
// run, build time, and a room-like scene as the simulator sees it (walls with
// many small triangles, some furniture, rays from inside). Single thread, so
// every rate is per core. Each query benchmark also checks a sample of its
// rays against brute force and reports disagreements as `mismatches`.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <random>
#include <utility>
#include <vector>

#include "tachy/geometry/bvh.hpp"
#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/ray_triangle.hpp"
#include "tachy/geometry/triangle_mesh.hpp"

namespace {

using tachy::geometry::Bvh;
using tachy::geometry::make_ray;
using tachy::geometry::make_segment_ray;
using tachy::geometry::Ray;
using tachy::geometry::TriangleMesh;
using tachy::geometry::WatertightRay;

constexpr int kRayPool = 1 << 16;

Eigen::Vector3d random_point(std::mt19937_64& rng, const Eigen::Vector3d& lo,
                             const Eigen::Vector3d& hi) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  return {lo.x() + u(rng) * (hi.x() - lo.x()), lo.y() + u(rng) * (hi.y() - lo.y()),
          lo.z() + u(rng) * (hi.z() - lo.z())};
}

Eigen::Vector3d random_unit(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  for (;;) {
    const Eigen::Vector3d v(g(rng), g(rng), g(rng));
    if (v.norm() > 1e-6) return v.normalized();
  }
}

// Box [lo, hi], each face n_u × n_v cells of two triangles (cells roughly
// `cell_m` wide); normals outwards, or inwards for a room's walls.
void add_box(TriangleMesh& mesh, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi,
             double cell_m, bool inward, std::uint32_t material) {
  for (int axis = 0; axis < 3; ++axis) {
    for (int side = 0; side < 2; ++side) {
      int u = (axis + 1) % 3;
      int v = (axis + 2) % 3;
      if ((side == 0) != inward) std::swap(u, v);
      const int nu = std::max(1, static_cast<int>(std::lround((hi[u] - lo[u]) / cell_m)));
      const int nv = std::max(1, static_cast<int>(std::lround((hi[v] - lo[v]) / cell_m)));
      const auto base = static_cast<std::uint32_t>(mesh.vertices.size());
      for (int j = 0; j <= nv; ++j) {
        for (int i = 0; i <= nu; ++i) {
          Eigen::Vector3d p;
          p[axis] = side == 0 ? lo[axis] : hi[axis];
          p[u] = lo[u] + (hi[u] - lo[u]) * i / nu;
          p[v] = lo[v] + (hi[v] - lo[v]) * j / nv;
          mesh.vertices.push_back(p);
        }
      }
      const auto at = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (nu + 1) + i); };
      for (int j = 0; j < nv; ++j) {
        for (int i = 0; i < nu; ++i) {
          mesh.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
          mesh.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
          mesh.material_ids.insert(mesh.material_ids.end(), {material, material});
        }
      }
    }
  }
}

// A unit-cube lattice of 12·n² triangles pushed onto a sphere of radius 2 m:
// a closed object of about `triangles` triangles.
TriangleMesh sphere_mesh(int triangles) {
  TriangleMesh mesh;
  const int n = std::max(1, static_cast<int>(std::lround(std::sqrt(triangles / 12.0))));
  add_box(mesh, Eigen::Vector3d::Constant(-1.0), Eigen::Vector3d::Constant(1.0), 2.0 / n, false, 0);
  for (auto& v : mesh.vertices) v = 2.0 * v.normalized();
  return mesh;
}

struct Room {
  TriangleMesh mesh;
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> furniture;  ///< boxes, lo/hi
  Eigen::Vector3d lo{0.0, 0.0, 0.0};
  Eigen::Vector3d hi{8.0, 6.0, 3.0};

  bool free(const Eigen::Vector3d& p) const {
    for (const auto& [flo, fhi] : furniture) {
      if ((p.array() > flo.array() - 0.05).all() && (p.array() < fhi.array() + 0.05).all()) return false;
    }
    return true;
  }
};

// 8 × 6 × 3 m room, walls in 6.5 cm cells, twelve pieces of furniture in
// 10 cm cells: 100 132 triangles in all.
const Room& room() {
  static const Room instance = [] {
    Room r;
    add_box(r.mesh, r.lo, r.hi, 0.065, true, 1);
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < 12; ++i) {
      const Eigen::Vector3d size(0.4 + 1.2 * u(rng), 0.4 + 0.8 * u(rng), 0.4 + 1.6 * u(rng));
      const Eigen::Vector3d flo(0.3 + u(rng) * (7.4 - size.x()), 0.3 + u(rng) * (5.4 - size.y()), 0.0);
      r.furniture.emplace_back(flo, flo + size);
      add_box(r.mesh, flo, flo + size, 0.1, false, 2);
    }
    return r;
  }();
  return instance;
}

std::vector<Ray> room_rays() {
  const Room& r = room();
  std::mt19937_64 rng(7);
  std::vector<Ray> rays;
  while (rays.size() < kRayPool) {
    const Eigen::Vector3d origin = random_point(rng, r.lo + Eigen::Vector3d::Constant(0.1),
                                                r.hi - Eigen::Vector3d::Constant(0.1));
    if (r.free(origin)) rays.push_back(make_ray(origin, random_unit(rng)));
  }
  return rays;
}

// Rays from a shell around the sphere, aimed at random points of its
// bounding cube: a mix of hits and misses.
std::vector<Ray> sphere_rays(int count) {
  std::mt19937_64 rng(11);
  std::vector<Ray> rays;
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector3d origin = 6.0 * random_unit(rng);
    const Eigen::Vector3d target = random_point(rng, Eigen::Vector3d::Constant(-2.5), Eigen::Vector3d::Constant(2.5));
    rays.push_back(make_ray(origin, target - origin));
  }
  return rays;
}

const TriangleMesh& cached_sphere(int triangles) {
  static std::map<int, std::unique_ptr<TriangleMesh>> cache;
  auto& slot = cache[triangles];
  if (!slot) slot = std::make_unique<TriangleMesh>(sphere_mesh(triangles));
  return *slot;
}

const Bvh& cached_bvh(const TriangleMesh& mesh) {
  static std::map<const TriangleMesh*, std::unique_ptr<Bvh>> cache;
  auto& slot = cache[&mesh];
  if (!slot) slot = std::make_unique<Bvh>(mesh);
  return *slot;
}

// Brute force as fast as it gets: vertices gathered once, every triangle per ray.
struct BruteForce {
  std::vector<std::array<Eigen::Vector3d, 3>> triangles;
  explicit BruteForce(const TriangleMesh& mesh) {
    for (const auto& t : mesh.triangles) {
      triangles.push_back({mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]});
    }
  }
  double nearest_t(const Ray& ray) const {
    const WatertightRay watertight(ray);
    double best = ray.t_max_m;
    bool hit = false;
    for (const auto& [a, b, c] : triangles) {
      if (const auto h = watertight.intersect(a, b, c, ray.t_min_m, best)) {
        best = h->t_m;
        hit = true;
      }
    }
    return hit ? best : -1.0;
  }
};

// Brute-force check of `samples` rays; returns how many disagree with the BVH.
int mismatches(const TriangleMesh& mesh, const Bvh& bvh, const std::vector<Ray>& rays, int samples) {
  const BruteForce brute(mesh);
  int bad = 0;
  for (int i = 0; i < samples && i < static_cast<int>(rays.size()); ++i) {
    const auto hit = bvh.intersect(rays[i]);
    const double t = brute.nearest_t(rays[i]);
    if (hit.has_value() != (t >= 0.0) || (hit && std::abs(hit->t_m - t) > 1e-9)) ++bad;
  }
  return bad;
}

void report_rays(benchmark::State& state, std::size_t rays, std::size_t hits) {
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["hit_fraction"] = static_cast<double>(hits) / static_cast<double>(rays);
}

void BM_BvhBuild(benchmark::State& state) {
  const TriangleMesh& mesh = cached_sphere(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    Bvh bvh(mesh);
    benchmark::DoNotOptimize(bvh);
  }
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
  state.counters["triangles_per_s"] = benchmark::Counter(
      static_cast<double>(mesh.triangle_count()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_BvhBuild)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_SphereBvhNearest(benchmark::State& state) {
  const TriangleMesh& mesh = cached_sphere(static_cast<int>(state.range(0)));
  const Bvh& bvh = cached_bvh(mesh);
  const auto rays = sphere_rays(kRayPool);
  std::size_t cast = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    for (const Ray& ray : rays) {
      const auto hit = bvh.intersect(ray);
      hits += hit.has_value();
      benchmark::DoNotOptimize(hit);
    }
    cast += rays.size();
  }
  report_rays(state, cast, hits);
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
  state.counters["mismatches"] = mismatches(mesh, bvh, rays, mesh.triangle_count() > 100000 ? 64 : 512);
}
BENCHMARK(BM_SphereBvhNearest)->Arg(1000)->Arg(10000)->Arg(100000)->Arg(1000000)->Unit(benchmark::kMillisecond);

void BM_SphereBruteForceNearest(benchmark::State& state) {
  const TriangleMesh& mesh = cached_sphere(static_cast<int>(state.range(0)));
  const BruteForce brute(mesh);
  // Few rays: brute force costs O(triangles) each.
  const auto rays = sphere_rays(mesh.triangle_count() > 5000 ? 256 : 4096);
  std::size_t cast = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    for (const Ray& ray : rays) {
      const double t = brute.nearest_t(ray);
      hits += t >= 0.0;
      benchmark::DoNotOptimize(t);
    }
    cast += rays.size();
  }
  report_rays(state, cast, hits);
  state.counters["triangles"] = static_cast<double>(mesh.triangle_count());
}
BENCHMARK(BM_SphereBruteForceNearest)->Arg(1000)->Arg(10000)->Unit(benchmark::kMillisecond);

void BM_RoomBvhNearest(benchmark::State& state) {
  const Room& r = room();
  const Bvh& bvh = cached_bvh(r.mesh);
  const auto rays = room_rays();
  std::size_t cast = 0;
  std::size_t hits = 0;
  for (auto _ : state) {
    for (const Ray& ray : rays) {
      const auto hit = bvh.intersect(ray);
      hits += hit.has_value();
      benchmark::DoNotOptimize(hit);
    }
    cast += rays.size();
  }
  report_rays(state, cast, hits);
  state.counters["triangles"] = static_cast<double>(r.mesh.triangle_count());
  state.counters["mismatches"] = mismatches(r.mesh, bvh, rays, 256);
}
BENCHMARK(BM_RoomBvhNearest)->Unit(benchmark::kMillisecond);

void BM_RoomBruteForceNearest(benchmark::State& state) {
  const Room& r = room();
  const BruteForce brute(r.mesh);
  auto rays = room_rays();
  rays.resize(32);
  std::size_t cast = 0;
  for (auto _ : state) {
    for (const Ray& ray : rays) benchmark::DoNotOptimize(brute.nearest_t(ray));
    cast += rays.size();
  }
  report_rays(state, cast, cast);
  state.counters["triangles"] = static_cast<double>(r.mesh.triangle_count());
}
BENCHMARK(BM_RoomBruteForceNearest)->Unit(benchmark::kMillisecond);

// Line of sight between two free points of the room (any hit, early exit).
void BM_RoomBvhOcclusion(benchmark::State& state) {
  const Room& r = room();
  const Bvh& bvh = cached_bvh(r.mesh);
  std::mt19937_64 rng(13);
  std::vector<Ray> rays;
  while (rays.size() < kRayPool) {
    const Eigen::Vector3d a = random_point(rng, r.lo + Eigen::Vector3d::Constant(0.1), r.hi - Eigen::Vector3d::Constant(0.1));
    const Eigen::Vector3d b = random_point(rng, r.lo + Eigen::Vector3d::Constant(0.1), r.hi - Eigen::Vector3d::Constant(0.1));
    if (r.free(a) && r.free(b)) rays.push_back(make_segment_ray(a, b));
  }
  std::size_t cast = 0;
  std::size_t blocked = 0;
  for (auto _ : state) {
    for (const Ray& ray : rays) blocked += bvh.occluded(ray);
    cast += rays.size();
  }
  report_rays(state, cast, blocked);
}
BENCHMARK(BM_RoomBvhOcclusion)->Unit(benchmark::kMillisecond);

// ICP's query: points measured up to a few cm off the walls and furniture.
void BM_RoomBvhClosestPoint(benchmark::State& state) {
  const Room& r = room();
  const Bvh& bvh = cached_bvh(r.mesh);
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> offset(-0.05, 0.05);
  std::vector<Eigen::Vector3d> points;
  for (const Ray& ray : room_rays()) {
    if (const auto hit = bvh.intersect(ray)) points.push_back(ray.at(hit->t_m) + Eigen::Vector3d(offset(rng), offset(rng), offset(rng)));
  }
  std::size_t queries = 0;
  for (auto _ : state) {
    for (const auto& p : points) benchmark::DoNotOptimize(bvh.closest_point(p));
    queries += points.size();
  }
  state.counters["queries_per_s"] = benchmark::Counter(static_cast<double>(queries), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RoomBvhClosestPoint)->Unit(benchmark::kMillisecond);

void BM_RoomBvhBuild(benchmark::State& state) {
  const Room& r = room();
  for (auto _ : state) {
    Bvh bvh(r.mesh);
    benchmark::DoNotOptimize(bvh);
  }
  state.counters["triangles"] = static_cast<double>(r.mesh.triangle_count());
  const auto stats = Bvh(r.mesh).stats();
  state.counters["nodes"] = static_cast<double>(stats.node_count);
  state.counters["max_depth"] = stats.max_depth;
}
BENCHMARK(BM_RoomBvhBuild)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
