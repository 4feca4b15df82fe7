// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_icp.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

namespace tachy::core {
namespace {

using Eigen::Vector3d;
using Matrix6d = Eigen::Matrix<double, 6, 6>;
using Vector6d = Eigen::Matrix<double, 6, 1>;

struct Linearisation {
  Eigen::MatrixXd normal;   ///< JᵀWJ, p × p
  Eigen::VectorXd rhs;      ///< −JᵀW·r
  double weighted_ss = 0.0; ///< Σ w r²
  double weight_sum = 0.0;
  std::size_t used = 0;     ///< samples with w > 0
};

double median_abs(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  double m = *mid;
  if (v.size() % 2 == 0) m = 0.5 * (m + *std::max_element(v.begin(), mid));
  return m;
}

double robust_weight(double r, double scale, const IcpOptions& o) {
  switch (o.loss) {
    case RobustLoss::kTukey: {
      const double u = r / (o.tukey_c * scale);
      return std::abs(u) < 1.0 ? (1.0 - u * u) * (1.0 - u * u) : 0.0;
    }
    case RobustLoss::kHuber: {
      const double k = o.huber_k * scale;
      return std::abs(r) <= k ? 1.0 : k / std::abs(r);
    }
    case RobustLoss::kLeastSquares: return 1.0;
  }
  return 1.0;
}

/// Correspondences, residuals and weights at pose T; fills samples.
Linearisation linearise(const CadModel& cad, std::span<const Vector3d> p, const Eigen::Isometry3d& T,
                        const IcpOptions& o, std::vector<IcpSample>& samples, double& scale, double scale_floor) {
  const int dim = o.dof == PoseDof::k6 ? 6 : 4;
  const Vector3d s = T.translation();
  std::vector<Vector3d> normals(p.size(), Vector3d::Zero());
  std::vector<bool> paired(p.size(), false);
  std::vector<double> abs_r;
  for (std::size_t i = 0; i < p.size(); ++i) {
    IcpSample& smp = samples[i];
    smp.p_instrument = p[i];
    smp.p_cad = T * p[i];
    smp.normal_cad = Vector3d::Zero();
    const auto c = cad.bvh().closest_point(smp.p_cad, o.max_correspondence_m);
    if (!c) {
      smp.residual_m = 0.0;
      continue;
    }
    normals[i] = cad.mesh().normal(c->triangle);
    if (normals[i].isZero()) continue;
    paired[i] = true;
    smp.normal_cad = normals[i];
    smp.closest_cad = c->point;
    smp.residual_m = normals[i].dot(smp.p_cad - c->point);
    abs_r.push_back(std::abs(smp.residual_m));
  }
  scale = std::max({o.min_scale_m, scale_floor, 1.4826 * median_abs(abs_r)});
  Linearisation lin;
  lin.normal = Eigen::MatrixXd::Zero(dim, dim);
  lin.rhs = Eigen::VectorXd::Zero(dim);
  for (std::size_t i = 0; i < p.size(); ++i) {
    IcpSample& smp = samples[i];
    smp.weight = paired[i] ? robust_weight(smp.residual_m, scale, o) : 0.0;
    smp.rejected = !(smp.weight > 0.0);
    if (smp.rejected) continue;
    const Vector3d arm = (smp.p_cad - s).cross(normals[i]);
    Eigen::VectorXd j(dim);
    if (dim == 6) {
      j << arm, normals[i];
    } else {
      j << arm.z(), normals[i];
    }
    lin.normal += smp.weight * j * j.transpose();
    lin.rhs -= smp.weight * smp.residual_m * j;
    lin.weighted_ss += smp.weight * smp.residual_m * smp.residual_m;
    lin.weight_sum += smp.weight;
    ++lin.used;
  }
  return lin;
}

}  // namespace

std::string_view to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::kTukey: return "tukey";
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kLeastSquares: return "least_squares";
  }
  return "tukey";
}

std::optional<RobustLoss> robust_loss_from_string(std::string_view text) {
  for (const auto l : {RobustLoss::kTukey, RobustLoss::kHuber, RobustLoss::kLeastSquares}) {
    if (to_string(l) == text) return l;
  }
  return std::nullopt;
}

RegistrationResult<IcpResult> refine_icp(const CadModel& cad, std::span<const Vector3d> p,
                                         const Eigen::Isometry3d& T_initial, const IcpOptions& o) {
  if (!(o.tukey_c > 0.0) || !(o.huber_k > 0.0) || !(o.min_scale_m > 0.0) || !(o.start_scale_m >= 0.0) || !(o.max_correspondence_m > 0.0) ||
      o.max_iterations < 1 || o.max_iterations > 1000 || !(o.translation_tol_m > 0.0) || !(o.rotation_tol_rad > 0.0) ||
      !(o.relative_step_tol >= 0.0)) {
    return RegistrationError{"invalid_params", "ICP options out of range (all scales > 0, 1 <= max_iterations <= 1000)"};
  }
  for (const auto& x : p) {
    if (!x.allFinite()) return RegistrationError{"invalid_params", "a measured point is not finite"};
  }
  if (!T_initial.matrix().allFinite()) return RegistrationError{"invalid_params", "the initial pose is not finite"};
  const int dim = o.dof == PoseDof::k6 ? 6 : 4;
  IcpResult out;
  out.dof = o.dof;
  out.samples.resize(p.size());
  Eigen::Isometry3d T = T_initial;
  double scale = 0.0;
  Linearisation lin;
  for (int it = 0; it < o.max_iterations; ++it) {
    out.iterations = it + 1;
    lin = linearise(cad, p, T, o, out.samples, scale, o.start_scale_m * std::ldexp(1.0, -it));
    if (lin.used < static_cast<std::size_t>(dim) + 2) {
      return RegistrationError{"too_few_points",
                               fmt::format("only {} of {} samples have a CAD correspondence within {:.3f} m and a "
                                           "non-zero weight; a {}-parameter pose needs at least {}",
                                           lin.used, p.size(), o.max_correspondence_m, dim, dim + 2),
                               {{"usable", lin.used}, {"samples", p.size()}}};
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(lin.normal);
    const double max_ev = eig.eigenvalues().maxCoeff();
    const double min_ev = eig.eigenvalues().minCoeff();
    if (!(min_ev > 1e-12 * max_ev)) {
      std::vector<double> ev(eig.eigenvalues().data(), eig.eigenvalues().data() + dim);
      return RegistrationError{"degenerate_geometry",
                               "the samples do not constrain every pose parameter (singular normal equations); "
                               "they probably lie on fewer than three non-parallel planes",
                               {{"eigenvalues", ev}}};
    }
    const Eigen::VectorXd x = lin.normal.ldlt().solve(lin.rhs);
    Vector3d omega = Vector3d::Zero();
    Vector3d delta;
    if (dim == 6) {
      omega = x.head<3>();
      delta = x.tail<3>();
    } else {
      omega.z() = x(0);
      delta = x.tail<3>();
    }
    const double angle = omega.norm();
    const Eigen::Matrix3d dR =
        angle > 0.0 ? Eigen::AngleAxisd(angle, omega / angle).toRotationMatrix() : Eigen::Matrix3d::Identity();
    // Rotation about the current station position: the position moves by δ only.
    T.linear() = dR * T.linear();
    T.translation() += delta;
    const double redundancy = lin.weight_sum - dim;
    const double sigma0_sq = redundancy > 0.0 ? lin.weighted_ss / redundancy : 0.0;
    out.last_step_sigmas = sigma0_sq > 0.0 ? std::sqrt(std::max(0.0, x.dot(lin.normal * x)) / sigma0_sq)
                                           : std::numeric_limits<double>::infinity();
    if ((delta.norm() < o.translation_tol_m && angle < o.rotation_tol_rad) || out.last_step_sigmas < o.relative_step_tol) {
      out.converged = true;
      break;
    }
  }
  // Re-orthonormalise (many small products) and evaluate at the final pose.
  const Eigen::Quaterniond q(T.linear());
  T.linear() = q.normalized().toRotationMatrix();
  lin = linearise(cad, p, T, o, out.samples, scale, 0.0);
  out.T_cad_instrument = T;
  out.scale_m = scale;
  double ss = 0.0;
  std::size_t kept = 0;
  for (const auto& s : out.samples) {
    if (s.rejected) {
      ++out.rejected;
    } else {
      ss += s.residual_m * s.residual_m;
      ++kept;
    }
  }
  out.rms_m = kept > 0 ? std::sqrt(ss / static_cast<double>(kept)) : 0.0;
  const double dof_left = lin.weight_sum - dim;
  out.sigma0_m = dof_left > 0.0 ? std::sqrt(lin.weighted_ss / dof_left) : 0.0;
  if (lin.used >= static_cast<std::size_t>(dim)) {
    const Eigen::MatrixXd inv = lin.normal.ldlt().solve(Eigen::MatrixXd::Identity(dim, dim));
    const Eigen::MatrixXd cov = out.sigma0_m * out.sigma0_m * inv;
    if (dim == 6) {
      out.covariance = cov;
    } else {
      // Map (ω_z, t) into the 6-vector (ω_x, ω_y, ω_z, t_x, t_y, t_z).
      const int map[4] = {2, 3, 4, 5};
      for (int a = 0; a < 4; ++a) {
        for (int b = 0; b < 4; ++b) out.covariance(map[a], map[b]) = cov(a, b);
      }
    }
  }
  for (int k = 0; k < 3; ++k) {
    out.rotation_sigma_rad(k) = std::sqrt(std::max(0.0, out.covariance(k, k)));
    out.position_sigma_m(k) = std::sqrt(std::max(0.0, out.covariance(3 + k, 3 + k)));
  }
  return out;
}

nlohmann::json covariance_json(const IcpResult& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 6; ++j) row.push_back(r.covariance(i, j));
    rows.push_back(std::move(row));
  }
  return {{"parameters", {"omega_x_rad", "omega_y_rad", "omega_z_rad", "t_x_m", "t_y_m", "t_z_m"}},
          {"position_sigma_m", {r.position_sigma_m.x(), r.position_sigma_m.y(), r.position_sigma_m.z()}},
          {"rotation_sigma_rad", {r.rotation_sigma_rad.x(), r.rotation_sigma_rad.y(), r.rotation_sigma_rad.z()}},
          {"heading_sigma_rad", r.rotation_sigma_rad.z()},
          {"sigma0_m", r.sigma0_m},
          {"covariance", std::move(rows)}};
}

}  // namespace tachy::core
