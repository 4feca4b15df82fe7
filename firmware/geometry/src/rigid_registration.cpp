// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/rigid_registration.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "tachy/geometry/plane_fit.hpp"

namespace tachy::geometry {
namespace {

// Centroid and spread of one set; collinear or coincident sets leave the
// rotation about their line undetermined.
FitResult<Eigen::Vector3d> checked_centroid(std::span<const Eigen::Vector3d> points, const char* name) {
  auto axes = principal_axes(points, fmt::format("fit_rigid_transform: set {}", name));
  if (!axes) return axes.error();
  const Eigen::Vector3d& s = axes->singular_values_m;
  if (s(1) <= kDegenerateSpreadRatio * s(0)) {
    return FitError{FitErrc::kCollinearPoints,
                    fmt::format("fit_rigid_transform: set {} is collinear (spread {:.3g} m across a {:.3g} m "
                                "line), the rotation about that line is undetermined",
                                name, s(1), s(0))};
  }
  return axes->centroid;
}

}  // namespace

FitResult<RigidRegistration> fit_rigid_transform(std::span<const Eigen::Vector3d> p_a,
                                                 std::span<const Eigen::Vector3d> p_b) {
  if (p_a.size() != p_b.size()) {
    return FitError{FitErrc::kSizeMismatch,
                    fmt::format("fit_rigid_transform: {} points in set a but {} in set b", p_a.size(), p_b.size())};
  }
  if (p_a.empty()) return FitError{FitErrc::kEmptyInput, "fit_rigid_transform: no point pairs"};
  if (p_a.size() < 3) {
    return FitError{FitErrc::kTooFewPoints,
                    fmt::format("fit_rigid_transform: a rigid transform needs at least 3 pairs, got {}", p_a.size())};
  }
  auto a_bar = checked_centroid(p_a, "a");
  if (!a_bar) return a_bar.error();
  auto b_bar = checked_centroid(p_b, "b");
  if (!b_bar) return b_bar.error();

  // Eqn. A.17: H = Σ (aᵢ − ā)(bᵢ − b̄)ᵀ.
  Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < p_a.size(); ++i) h += (p_a[i] - *a_bar) * (p_b[i] - *b_bar).transpose();
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(h, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d sigma = svd.singularValues();
  if (sigma(1) <= kDegenerateSpreadRatio * sigma(0)) {
    return FitError{FitErrc::kCollinearPoints,
                    fmt::format("fit_rigid_transform: the cross-covariance has rank < 2 (singular values "
                                "{:.3g}, {:.3g}, {:.3g} m²), the pairs do not determine a rotation",
                                sigma(0), sigma(1), sigma(2))};
  }
  const Eigen::Matrix3d& u = svd.matrixU();
  const Eigen::Matrix3d& v = svd.matrixV();
  // Eqn. A.19: the det term turns the best orthogonal matrix into the best rotation.
  const double det = (v * u.transpose()).determinant();
  const Eigen::Vector3d flip(1.0, 1.0, det < 0.0 ? -1.0 : 1.0);
  const Eigen::Matrix3d r = v * flip.asDiagonal() * u.transpose();

  RigidRegistration out;
  out.T_b_a.linear() = r;
  out.T_b_a.translation() = *b_bar - r * *a_bar;  // eqn. A.20
  out.cross_covariance_singular_values = sigma;
  out.residuals_m.reserve(p_a.size());
  double sum_sq = 0.0;
  for (std::size_t i = 0; i < p_a.size(); ++i) {
    // Relative to the centroids, so far-from-origin coordinates keep precision.
    const double e = (r * (p_a[i] - *a_bar) - (p_b[i] - *b_bar)).norm();
    out.residuals_m.push_back(e);
    sum_sq += e * e;
    out.max_residual_m = std::max(out.max_residual_m, e);
  }
  out.rms_m = std::sqrt(sum_sq / static_cast<double>(p_a.size()));
  out.reflection_rejected =
      det < 0.0 && sigma(2) > kDegenerateSpreadRatio * sigma(0) && 4.0 * sigma(2) > 0.5 * sum_sq;
  return out;
}

}  // namespace tachy::geometry
