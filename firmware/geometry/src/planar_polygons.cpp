// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/planar_polygons.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <deque>
#include <map>
#include <stdexcept>
#include <utility>

namespace tachy::geometry {
namespace {

using Eigen::Vector2d;
using Eigen::Vector3d;

using EdgeKey = std::pair<std::uint32_t, std::uint32_t>;

EdgeKey edge_key(std::uint32_t a, std::uint32_t b) { return a < b ? EdgeKey{a, b} : EdgeKey{b, a}; }

/// Vertex ids after welding positions on a grid of the weld tolerance.
std::vector<std::uint32_t> weld_vertices(const TriangleMesh& mesh, double tolerance_m) {
  std::map<std::array<long long, 3>, std::uint32_t> cells;
  std::vector<std::uint32_t> id(mesh.vertices.size());
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const Vector3d& v = mesh.vertices[i];
    const std::array<long long, 3> key{std::llround(v.x() / tolerance_m), std::llround(v.y() / tolerance_m),
                                       std::llround(v.z() / tolerance_m)};
    const auto [it, inserted] = cells.emplace(key, static_cast<std::uint32_t>(i));
    id[i] = it->second;
  }
  return id;
}

double segment_distance(const Vector3d& p, const Vector3d& a, const Vector3d& b) {
  const Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

void chain_loops(PlanarPolygon& poly) {
  std::vector<bool> used(poly.boundary_edges.size(), false);
  const double tol2 = 1e-18 + 1e-12 * (poly.max_2d - poly.min_2d).squaredNorm();
  for (std::size_t start = 0; start < poly.boundary_edges.size(); ++start) {
    if (used[start]) continue;
    std::vector<Vector3d> loop;
    std::size_t current = start;
    // Bounded by the edge count: every step consumes one edge.
    for (std::size_t step = 0; step < poly.boundary_edges.size(); ++step) {
      used[current] = true;
      loop.push_back(poly.boundary_edges[current][0]);
      const Vector3d& end = poly.boundary_edges[current][1];
      if ((end - loop.front()).squaredNorm() <= tol2) break;
      std::size_t next = poly.boundary_edges.size();
      for (std::size_t e = 0; e < poly.boundary_edges.size(); ++e) {
        if (!used[e] && (poly.boundary_edges[e][0] - end).squaredNorm() <= tol2) {
          next = e;
          break;
        }
      }
      if (next == poly.boundary_edges.size()) break;  // open chain (non-manifold input): keep what we have
      current = next;
    }
    poly.outline_loops.push_back(std::move(loop));
  }
}

}  // namespace

Vector2d PlanarPolygon::to_2d(const Vector3d& p) const {
  const Vector3d d = p - plane.point;
  return {d.dot(u_axis), d.dot(v_axis)};
}

Vector3d PlanarPolygon::from_2d(const Vector2d& uv) const { return plane.point + uv.x() * u_axis + uv.y() * v_axis; }

bool PlanarPolygon::contains_projection(const Vector3d& p) const {
  const Vector2d q = to_2d(p);
  const double eps = 1e-9 * std::max(1.0, (max_2d - min_2d).norm());
  if (q.x() < min_2d.x() - eps || q.y() < min_2d.y() - eps || q.x() > max_2d.x() + eps || q.y() > max_2d.y() + eps) {
    return false;
  }
  for (const auto& t : triangles_2d) {
    const auto cross = [](const Vector2d& a, const Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); };
    const double area2 = cross(t[1] - t[0], t[2] - t[0]);
    if (std::abs(area2) <= 0.0) continue;
    const double scale = std::max((t[1] - t[0]).norm(), (t[2] - t[0]).norm());
    const double w0 = cross(t[1] - q, t[2] - q) / area2;
    const double w1 = cross(t[2] - q, t[0] - q) / area2;
    const double w2 = 1.0 - w0 - w1;
    const double tol = eps / std::max(scale, 1e-12);
    if (w0 >= -tol && w1 >= -tol && w2 >= -tol) return true;
  }
  return false;
}

double PlanarPolygon::distance_to_outline_m(const Vector3d& p) const {
  const Vector3d q = plane.project(p);
  double best = std::numeric_limits<double>::infinity();
  for (const auto& e : boundary_edges) best = std::min(best, segment_distance(q, e[0], e[1]));
  return best;
}

double PlanarPolygon::distance_m(const Vector3d& p) const {
  const double normal_m = plane.signed_distance_m(p);
  if (contains_projection(p)) return std::abs(normal_m);
  const double outline_m = distance_to_outline_m(p);
  return std::sqrt(normal_m * normal_m + outline_m * outline_m);
}

PolygonSet merge_coplanar_faces(const TriangleMesh& mesh, const CoplanarMergeOptions& options) {
  if (!mesh.is_consistent()) throw std::invalid_argument("merge_coplanar_faces: inconsistent mesh");
  if (!(options.angle_tolerance_rad > 0.0) || !(options.distance_tolerance_m > 0.0) ||
      !(options.weld_tolerance_m > 0.0) || !std::isfinite(options.angle_tolerance_rad) ||
      !std::isfinite(options.distance_tolerance_m) || !std::isfinite(options.weld_tolerance_m)) {
    throw std::invalid_argument("merge_coplanar_faces: tolerances must be finite and > 0");
  }
  for (const auto& v : mesh.vertices) {
    if (!v.allFinite()) throw std::invalid_argument("merge_coplanar_faces: non-finite vertex");
  }
  const std::vector<std::uint32_t> vid = weld_vertices(mesh, options.weld_tolerance_m);
  const std::size_t n = mesh.triangles.size();
  std::vector<Vector3d> normals(n);
  std::map<EdgeKey, std::vector<std::uint32_t>> edge_triangles;
  for (std::size_t t = 0; t < n; ++t) {
    normals[t] = mesh.normal(t);
    const auto& tri = mesh.triangles[t];
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = vid[tri[static_cast<std::size_t>(k)]];
      const std::uint32_t b = vid[tri[static_cast<std::size_t>((k + 1) % 3)]];
      if (a != b) edge_triangles[edge_key(a, b)].push_back(static_cast<std::uint32_t>(t));
    }
  }

  PolygonSet out;
  out.polygon_of_triangle.assign(n, kNoPolygon);
  const double cos_tol = std::cos(options.angle_tolerance_rad);
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (out.polygon_of_triangle[seed] != kNoPolygon || normals[seed].isZero()) continue;
    const auto polygon_id = static_cast<std::uint32_t>(out.polygons.size());
    const Vector3d seed_n = normals[seed];
    const Vector3d seed_p = mesh.vertices[mesh.triangles[seed][0]];
    std::vector<std::uint32_t> members;
    std::deque<std::uint32_t> queue{static_cast<std::uint32_t>(seed)};
    out.polygon_of_triangle[seed] = polygon_id;
    while (!queue.empty()) {
      const std::uint32_t t = queue.front();
      queue.pop_front();
      members.push_back(t);
      const auto& tri = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = vid[tri[static_cast<std::size_t>(k)]];
        const std::uint32_t b = vid[tri[static_cast<std::size_t>((k + 1) % 3)]];
        if (a == b) continue;
        for (const std::uint32_t o : edge_triangles[edge_key(a, b)]) {
          if (out.polygon_of_triangle[o] != kNoPolygon || normals[o].isZero()) continue;
          if (normals[o].dot(seed_n) < cos_tol) continue;
          bool on_plane = true;
          for (const auto vi : mesh.triangles[o]) {
            on_plane = on_plane && std::abs(seed_n.dot(mesh.vertices[vi] - seed_p)) <= options.distance_tolerance_m;
          }
          if (!on_plane) continue;
          out.polygon_of_triangle[o] = polygon_id;
          queue.push_back(o);
        }
      }
    }
    std::sort(members.begin(), members.end());

    PlanarPolygon poly;
    Vector3d weighted_normal = Vector3d::Zero();
    Vector3d weighted_centroid = Vector3d::Zero();
    double area = 0.0;
    for (const auto t : members) {
      const auto& tri = mesh.triangles[t];
      const Vector3d& a = mesh.vertices[tri[0]];
      const Vector3d& b = mesh.vertices[tri[1]];
      const Vector3d& c = mesh.vertices[tri[2]];
      const Vector3d cross = (b - a).cross(c - a);
      const double tri_area = 0.5 * cross.norm();
      weighted_normal += cross;
      weighted_centroid += tri_area * (a + b + c) / 3.0;
      area += tri_area;
    }
    poly.triangles = members;
    poly.area_m2 = area;
    poly.plane.normal = weighted_normal.normalized();
    poly.plane.point = weighted_centroid / area;
    const Vector3d& nn = poly.plane.normal;
    int least = 0;
    for (int k = 1; k < 3; ++k) {
      if (std::abs(nn[k]) < std::abs(nn[least])) least = k;
    }
    const Vector3d e = Vector3d::Unit(least);
    poly.u_axis = (e - e.dot(nn) * nn).normalized();
    poly.v_axis = nn.cross(poly.u_axis);

    // Boundary: edges used once within the polygon, in their triangle's direction.
    std::map<EdgeKey, int> uses;
    for (const auto t : members) {
      const auto& tri = mesh.triangles[t];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t a = vid[tri[static_cast<std::size_t>(k)]];
        const std::uint32_t b = vid[tri[static_cast<std::size_t>((k + 1) % 3)]];
        if (a != b) ++uses[edge_key(a, b)];
      }
    }
    poly.min_2d = Vector2d::Constant(std::numeric_limits<double>::infinity());
    poly.max_2d = -poly.min_2d;
    for (const auto t : members) {
      const auto& tri = mesh.triangles[t];
      std::array<Vector2d, 3> t2;
      for (int k = 0; k < 3; ++k) {
        const auto ks = static_cast<std::size_t>(k);
        t2[ks] = poly.to_2d(mesh.vertices[tri[ks]]);
        poly.min_2d = poly.min_2d.cwiseMin(t2[ks]);
        poly.max_2d = poly.max_2d.cwiseMax(t2[ks]);
        const std::uint32_t a = vid[tri[ks]];
        const std::uint32_t b = vid[tri[(ks + 1) % 3]];
        if (a != b && uses[edge_key(a, b)] == 1) {
          poly.boundary_edges.push_back({mesh.vertices[a], mesh.vertices[b]});
        }
      }
      poly.triangles_2d.push_back(t2);
    }
    chain_loops(poly);
    out.polygons.push_back(std::move(poly));
  }
  return out;
}

}  // namespace tachy::geometry
