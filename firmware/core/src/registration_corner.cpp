// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_corner.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "tachy/geometry/ransac.hpp"
#include "tachy/geometry/rotations.hpp"

namespace tachy::core {
namespace {

using Eigen::Vector3d;

nlohmann::json xyz(const Vector3d& p) { return {p.x(), p.y(), p.z()}; }

std::size_t wrap_index(long long i, std::size_t n) {
  const auto m = static_cast<long long>(n);
  return static_cast<std::size_t>(((i % m) + m) % m);
}

/// Fits a plane to the points of one group; nullopt when it has fewer than
/// three points or they are collinear.
std::optional<geometry::Plane> fit_group(std::span<const Vector3d> points, const std::vector<int>& labels, int group) {
  std::vector<Vector3d> members;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (labels[i] == group) members.push_back(points[i]);
  }
  if (members.size() < 3) return std::nullopt;
  auto fit = geometry::fit_plane(members);
  if (!fit) return std::nullopt;
  return fit->plane;
}

/// Renumbers labels so that groups are 0 … G−1 in their scan order, dropping
/// empty ones; returns G.
int compact_groups(std::vector<int>& labels, int group_count) {
  std::vector<int> count(static_cast<std::size_t>(group_count), 0);
  for (const int l : labels) {
    if (l >= 0) ++count[static_cast<std::size_t>(l)];
  }
  std::vector<int> remap(static_cast<std::size_t>(group_count), -1);
  int next = 0;
  for (int g = 0; g < group_count; ++g) {
    if (count[static_cast<std::size_t>(g)] > 0) remap[static_cast<std::size_t>(g)] = next++;
  }
  for (int& l : labels) {
    if (l >= 0) l = remap[static_cast<std::size_t>(l)];
  }
  return next;
}

bool similar_planes(const geometry::Plane& a, const geometry::Plane& b, std::span<const Vector3d> points,
                    const std::vector<int>& labels, int group_b, const CornerEstimationOptions& o) {
  if (std::abs(a.normal.dot(b.normal)) < std::cos(o.merge_angle_rad)) return false;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (labels[i] == group_b && std::abs(a.signed_distance_m(points[i])) > o.merge_distance_m) return false;
  }
  return true;
}

nlohmann::json plane_json(const DetectedPlane& p) {
  return {{"normal", xyz(p.plane.normal)},
          {"point", xyz(p.plane.point)},
          {"points", p.group_points.size()},
          {"inliers", p.inliers.size()}};
}

}  // namespace

Eigen::Isometry3d CornerFrame::pose() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = axes;
  t.translation() = origin;
  return t;
}

std::vector<double> interior_angles(std::span<const Vector3d> points) {
  const std::size_t n = points.size();
  std::vector<double> out(n, 0.0);
  if (n < 3) return out;
  for (std::size_t i = 0; i < n; ++i) {
    // Eqn. 6.3: vᵢ from xᵢ to xᵢ₊₁, vᵢ₋₁ from xᵢ₋₁ to xᵢ (closed polygon).
    const Vector3d next = points[wrap_index(static_cast<long long>(i) + 1, n)] - points[i];
    const Vector3d prev = points[i] - points[wrap_index(static_cast<long long>(i) - 1, n)];
    const double ln = next.norm(), lp = prev.norm();
    if (!(ln > 0.0) || !(lp > 0.0)) continue;
    out[i] = std::acos(std::clamp(next.dot(prev) / (ln * lp), -1.0, 1.0));
  }
  return out;
}

std::vector<double> reduce_angles(std::span<const double> angles_rad, std::size_t scan_points) {
  const double alpha_s = 2.0 * std::numbers::pi / static_cast<double>(scan_points + 1);  // eqn. 6.4
  std::vector<double> out;
  out.reserve(angles_rad.size());
  for (const double a : angles_rad) out.push_back(std::max(std::abs(a) - alpha_s, 0.0));
  return out;
}

std::vector<std::size_t> detect_peaks(std::span<const double> reduced_angles_rad, double threshold_rad) {
  std::vector<std::size_t> peaks;
  bool plateau = false;  // Alg. 1's state s
  for (std::size_t i = 0; i < reduced_angles_rad.size(); ++i) {
    if (!plateau && reduced_angles_rad[i] > threshold_rad) {
      peaks.push_back(i);
      plateau = true;
    } else {
      plateau = false;
    }
  }
  return peaks;
}

std::vector<std::size_t> suppress_peaks(std::span<const std::size_t> peaks, std::size_t point_count,
                                        std::size_t min_gap) {
  std::vector<std::size_t> kept;
  if (peaks.empty()) return kept;
  const auto n = static_cast<long long>(point_count);
  const auto gap = static_cast<long long>(min_gap);
  long long previous = static_cast<long long>(peaks.back()) - n;
  for (const std::size_t p : peaks) {
    const auto idx = static_cast<long long>(p);
    if (idx - previous > gap) {
      kept.push_back(p);
      previous = idx;
    }
  }
  if (kept.size() > 1 && static_cast<long long>(kept.front()) + n - static_cast<long long>(kept.back()) <= gap) {
    kept.pop_back();
  }
  return kept;
}

RegistrationResult<CornerFrame> corner_frame_from_planes(const std::array<geometry::Plane, 3>& planes,
                                                         std::span<const Vector3d> voters, const Vector3d& up,
                                                         std::array<std::size_t, 3>* order,
                                                         std::array<int, 2>* votes_positive,
                                                         std::array<int, 2>* votes_negative) {
  Eigen::Matrix3d n;
  Vector3d b;
  for (int i = 0; i < 3; ++i) {
    n.row(i) = planes[static_cast<std::size_t>(i)].normal.transpose();
    b(i) = planes[static_cast<std::size_t>(i)].normal.dot(planes[static_cast<std::size_t>(i)].point);
  }
  const double det = n.determinant();
  if (!(std::abs(det) > 1e-3)) {
    return RegistrationError{"degenerate_geometry",
                             fmt::format("the three planes have no unique intersection (|det| = {:.3g})", std::abs(det))};
  }
  CornerFrame frame;
  frame.origin = n.partialPivLu().solve(b);

  // Eqn. 6.7 (see the header on its reading): the z-plane is the one whose
  // normal is closest to ±up.
  std::size_t iz = 0;
  for (std::size_t l = 1; l < 3; ++l) {
    if (std::abs(up.dot(planes[l].normal)) > std::abs(up.dot(planes[iz].normal))) iz = l;
  }
  Vector3d z = planes[iz].normal;
  if (z.dot(up) < 0.0) z = -z;
  std::array<std::size_t, 2> rest{};
  for (std::size_t l = 0, k = 0; l < 3; ++l) {
    if (l != iz) rest[k++] = l;
  }
  // Half-space votes: points off a plane say on which side of it they lie.
  double reach = 0.0;
  for (const auto& p : voters) reach = std::max(reach, (p - frame.origin).norm());
  const double on_plane_m = 0.05 * reach;
  std::array<Vector3d, 2> axis;
  std::array<int, 2> pos{}, neg{};
  for (std::size_t k = 0; k < 2; ++k) {
    const Vector3d& nk = planes[rest[k]].normal;
    for (const auto& p : voters) {
      const double c = (p - frame.origin).dot(nk);
      if (c > on_plane_m) ++pos[k];
      if (c < -on_plane_m) ++neg[k];
    }
    if (pos[k] == neg[k]) {
      return RegistrationError{"ambiguous_corner",
                               fmt::format("the half-space vote for a corner axis is tied ({} : {})", pos[k], neg[k]),
                               {{"votes_positive", pos[k]}, {"votes_negative", neg[k]}}};
    }
    axis[k] = pos[k] > neg[k] ? nk : Vector3d(-nk);
    if (pos[k] < neg[k]) std::swap(pos[k], neg[k]);
  }
  std::size_t ix = 0, iy = 1;
  if (axis[0].cross(axis[1]).dot(z) < 0.0) std::swap(ix, iy);
  Eigen::Matrix3d m;
  m.col(0) = axis[ix];
  m.col(1) = axis[iy];
  m.col(2) = z;
  frame.axes = geometry::nearest_rotation(m);
  if (order) *order = {rest[ix], rest[iy], iz};
  if (votes_positive) *votes_positive = {pos[ix], pos[iy]};
  if (votes_negative) *votes_negative = {neg[ix], neg[iy]};
  return frame;
}

RegistrationResult<MeasuredCorner> estimate_corner(std::span<const Vector3d> points, std::size_t scan_points,
                                                   const CornerEstimationOptions& o) {
  const std::size_t n = points.size();
  if (n < 9) {
    return RegistrationError{"too_few_points",
                             fmt::format("corner estimation needs at least 9 measured points (three planes of three), got {}", n),
                             {{"points", n}}};
  }
  for (const auto& p : points) {
    if (!p.allFinite()) return RegistrationError{"invalid_params", "a measured point is not finite"};
  }
  CornerDiagnostics diag;
  diag.interior_angles_rad = interior_angles(points);
  diag.reduced_angles_rad = reduce_angles(diag.interior_angles_rad, std::max(scan_points, n));
  diag.peaks = detect_peaks(diag.reduced_angles_rad, o.peak_threshold_rad);
  diag.filtered_peaks = suppress_peaks(diag.peaks, n, o.min_peak_gap);

  // Initial groups: the runs between successive peaks, cyclically.
  std::vector<int> labels(n, 0);
  int groups = 1;
  if (diag.filtered_peaks.size() > 1) {
    const auto& f = diag.filtered_peaks;
    groups = static_cast<int>(f.size());
    for (std::size_t j = 0; j < f.size(); ++j) {
      const std::size_t end = j + 1 < f.size() ? f[j + 1] : f[0] + n;
      for (std::size_t i = f[j]; i < end; ++i) labels[i % n] = static_cast<int>(j);
    }
  }

  // EM on connected groups (eqn. 6.5).
  for (int it = 0; it < o.max_em_iterations; ++it) {
    diag.em_iterations = it + 1;
    // M-step: fit, then merge adjacent groups on the same plane.
    bool merged = false;
    std::vector<std::optional<geometry::Plane>> fits(static_cast<std::size_t>(groups));
    for (int g = 0; g < groups; ++g) fits[static_cast<std::size_t>(g)] = fit_group(points, labels, g);
    for (int g = 0; groups > 1 && g < groups; ++g) {
      const int h = (g + 1) % groups;
      const auto& a = fits[static_cast<std::size_t>(g)];
      const auto& bb = fits[static_cast<std::size_t>(h)];
      if (g == h || !a || !bb) continue;
      if (similar_planes(*a, *bb, points, labels, h, o) && similar_planes(*bb, *a, points, labels, g, o)) {
        for (int& l : labels) {
          if (l == h) l = g;
        }
        merged = true;
        break;  // one merge per iteration keeps the cyclic order simple
      }
    }
    if (merged) {
      groups = compact_groups(labels, groups);
      continue;
    }
    // E-step: k-means restricted to the own group and its neighbours.
    bool changed = false;
    std::vector<int> next = labels;
    for (std::size_t i = 0; i < n; ++i) {
      const int m = labels[i];
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (const int delta : {0, -1, 1}) {
        const int j = static_cast<int>(wrap_index(static_cast<long long>(m) + delta, static_cast<std::size_t>(groups)));
        const auto& fit = fits[static_cast<std::size_t>(j)];
        if (!fit) continue;
        const double d = std::abs(fit->signed_distance_m(points[i]));
        if (d < best_d) {
          best_d = d;
          best = j;
        }
      }
      if (best >= 0 && best != m) {
        next[i] = best;
        changed = true;
      }
    }
    labels = std::move(next);
    groups = compact_groups(labels, groups);
    if (!changed) break;
  }

  // RANSAC planes per group. A group may hold more than one plane when an
  // edge seen at a grazing angle turned the polygon by less than α_thr (no
  // peak): the group's RANSAC outliers are searched again (sequential
  // RANSAC), an extra plane needing min_extra_plane_inliers.
  for (int g = 0; g < groups; ++g) {
    std::vector<std::size_t> remaining;
    for (std::size_t i = 0; i < n; ++i) {
      if (labels[i] == g) remaining.push_back(i);
    }
    for (int round = 0; round < 3; ++round) {
      const std::size_t need = round == 0 ? 3 : o.min_extra_plane_inliers;
      if (remaining.size() < need) break;
      std::vector<Vector3d> members;
      for (const auto i : remaining) members.push_back(points[i]);
      geometry::RansacOptions ro;
      ro.inlier_threshold_m = o.ransac_inlier_m;
      ro.seed = o.ransac_seed + static_cast<std::uint64_t>(g * 3 + round);
      auto r = geometry::ransac_plane(members, ro);
      if (!r || r->inliers.size() < need) break;
      DetectedPlane dp;
      dp.plane = r->fit.plane;
      dp.group_points = remaining;
      std::vector<std::size_t> rest;
      std::size_t k = 0;
      for (std::size_t m = 0; m < remaining.size(); ++m) {
        if (k < r->inliers.size() && r->inliers[k] == m) {
          dp.inliers.push_back(remaining[m]);
          ++k;
        } else {
          rest.push_back(remaining[m]);
        }
      }
      diag.planes.push_back(std::move(dp));
      remaining = std::move(rest);
    }
  }
  // The same plane found in two groups (or twice in one) is one plane.
  for (std::size_t a = 0; a < diag.planes.size(); ++a) {
    for (std::size_t b = a + 1; b < diag.planes.size();) {
      auto& pa = diag.planes[a];
      const auto& pb = diag.planes[b];
      bool same = std::abs(pa.plane.normal.dot(pb.plane.normal)) >= std::cos(o.merge_angle_rad);
      for (const auto i : pb.inliers) same = same && std::abs(pa.plane.signed_distance_m(points[i])) <= o.merge_distance_m;
      if (!same) {
        ++b;
        continue;
      }
      std::vector<std::size_t> joined = pa.inliers;
      joined.insert(joined.end(), pb.inliers.begin(), pb.inliers.end());
      std::sort(joined.begin(), joined.end());
      std::vector<Vector3d> pts;
      for (const auto i : joined) pts.push_back(points[i]);
      if (auto fit = geometry::fit_plane(pts)) pa.plane = fit->plane;
      pa.inliers = std::move(joined);
      pa.group_points.insert(pa.group_points.end(), pb.group_points.begin(), pb.group_points.end());
      diag.planes.erase(diag.planes.begin() + static_cast<std::ptrdiff_t>(b));
    }
  }
  diag.labels = labels;

  const auto found_json = [&] {
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& p : diag.planes) planes.push_back(plane_json(p));
    return planes;
  };
  if (diag.planes.size() < 3) {
    const char* kind = diag.planes.empty() ? "nothing planar" : diag.planes.size() == 1 ? "a single wall" : "an edge (two planes)";
    return RegistrationError{"not_a_corner",
                             fmt::format("the scan found {} plane{} ({}); a corner needs three", diag.planes.size(),
                                         diag.planes.size() == 1 ? "" : "s", kind),
                             {{"planes_found", diag.planes.size()}, {"planes", found_json()}, {"points", n}}};
  }

  // Eqn. 6.6: the most supported plane, then the pair maximising C_c; with an
  // aim, only triples meeting inside the scanned cone count, and the most
  // supported plane that is part of one such triple is taken as i.
  const auto inside_aim = [&](std::size_t i, std::size_t j, std::size_t k) {
    if (!o.aim) return true;
    Eigen::Matrix3d m;
    Vector3d rhs;
    const std::array<std::size_t, 3> ids{i, j, k};
    for (int r = 0; r < 3; ++r) {
      const auto& pl = diag.planes[ids[static_cast<std::size_t>(r)]].plane;
      m.row(r) = pl.normal.transpose();
      rhs(r) = pl.normal.dot(pl.point);
    }
    if (!(std::abs(m.determinant()) > 1e-3)) return false;
    const Vector3d x = m.partialPivLu().solve(rhs);
    const double angle = std::atan2(x.cross(*o.aim).norm(), x.dot(*o.aim));
    return angle <= o.max_aim_angle_rad;
  };
  std::vector<std::size_t> by_support(diag.planes.size());
  for (std::size_t l = 0; l < by_support.size(); ++l) by_support[l] = l;
  std::stable_sort(by_support.begin(), by_support.end(), [&](std::size_t a, std::size_t b) {
    return diag.planes[a].inliers.size() > diag.planes[b].inliers.size();
  });
  double best_cc = -1.0, best_span = 0.0;
  std::array<std::size_t, 3> pick{};
  bool any_inside = false;
  for (const std::size_t i_best : by_support) {
    for (std::size_t j = 0; j < diag.planes.size(); ++j) {
      for (std::size_t k = j + 1; k < diag.planes.size(); ++k) {
        if (j == i_best || k == i_best) continue;
        const auto& pi = diag.planes[i_best];
        const auto& pj = diag.planes[j];
        const auto& pk = diag.planes[k];
        const double c1 = std::abs(pi.plane.normal.cross(pj.plane.normal).dot(pk.plane.normal));
        const double c2 = static_cast<double>(pi.inliers.size() + pj.inliers.size() + pk.inliers.size()) /
                          static_cast<double>(n);
        const double cc = o.c1 * c1 + o.c2 * c2;
        if (c1 < o.min_span || !inside_aim(i_best, j, k)) continue;
        any_inside = true;
        if (cc > best_cc) {
          best_cc = cc;
          best_span = c1;
          pick = {i_best, j, k};
        }
      }
    }
    if (any_inside) break;
  }
  if (!any_inside) {
    return RegistrationError{"not_a_corner",
                             o.aim ? fmt::format("no three of the {} planes found span a corner inside the scanned "
                                                 "cone ({:.4f} rad about the aim)",
                                                 diag.planes.size(), o.max_aim_angle_rad)
                                   : fmt::format("no three of the {} planes found span a corner (|(ni x nj).nk| < {:.2f})",
                                                 diag.planes.size(), o.min_span),
                             {{"planes_found", diag.planes.size()}, {"planes", found_json()}}};
  }
  diag.fitness = best_cc;
  diag.span = best_span;
  MeasuredCorner corner;
  const std::array<geometry::Plane, 3> planes{diag.planes[pick[0]].plane, diag.planes[pick[1]].plane,
                                              diag.planes[pick[2]].plane};
  std::array<std::size_t, 3> order{};
  auto frame = corner_frame_from_planes(planes, points, o.up, &order, &corner.votes_positive, &corner.votes_negative);
  if (auto* e = std::get_if<RegistrationError>(&frame)) {
    e->data["planes"] = found_json();
    return *e;
  }
  corner.frame = std::get<CornerFrame>(frame);
  for (std::size_t a = 0; a < 3; ++a) {
    corner.planes[a] = diag.planes[pick[order[a]]];
    if (corner.planes[a].plane.normal.dot(corner.frame.axes.col(static_cast<Eigen::Index>(a))) < 0.0) {
      corner.planes[a].plane.normal = -corner.planes[a].plane.normal;
    }
    diag.selected[a] = pick[order[a]];
  }
  corner.diagnostics = std::move(diag);
  return corner;
}

nlohmann::json corner_diagnostics_json(const CornerDiagnostics& d) {
  nlohmann::json planes = nlohmann::json::array();
  for (const auto& p : d.planes) planes.push_back(plane_json(p));
  return {{"interior_angles_rad", d.interior_angles_rad},
          {"peaks", d.peaks},
          {"filtered_peaks", d.filtered_peaks},
          {"labels", d.labels},
          {"em_iterations", d.em_iterations},
          {"planes", std::move(planes)},
          {"selected", d.selected},
          {"span", d.span},
          {"fitness", d.fitness}};
}

}  // namespace tachy::core
