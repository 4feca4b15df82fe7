// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/rotations.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>
#include <cmath>
#include <stdexcept>

namespace tachy::geometry {

Eigen::Matrix3d rot_x(double alpha_rad) {
  const double c = std::cos(alpha_rad);
  const double s = std::sin(alpha_rad);
  Eigen::Matrix3d R;
  R << 1.0, 0.0, 0.0,  //
      0.0, c, -s,      //
      0.0, s, c;
  return R;
}

Eigen::Matrix3d rot_y(double beta_rad) {
  const double c = std::cos(beta_rad);
  const double s = std::sin(beta_rad);
  Eigen::Matrix3d R;
  R << c, 0.0, s,     //
      0.0, 1.0, 0.0,  //
      -s, 0.0, c;
  return R;
}

Eigen::Matrix3d rot_z(double gamma_rad) {
  const double c = std::cos(gamma_rad);
  const double s = std::sin(gamma_rad);
  Eigen::Matrix3d R;
  R << c, -s, 0.0,  //
      s, c, 0.0,    //
      0.0, 0.0, 1.0;
  return R;
}

namespace {

Eigen::Isometry3d pure_translation(const Eigen::Vector3d& t_m) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = t_m;
  return T;
}

Eigen::Isometry3d pure_rotation(const Eigen::Matrix3d& R) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  return T;
}

bool all_finite(const Eigen::Matrix3d& M) { return M.allFinite(); }

}  // namespace

Eigen::Isometry3d trans_x(double x_m) { return pure_translation({x_m, 0.0, 0.0}); }
Eigen::Isometry3d trans_y(double y_m) { return pure_translation({0.0, y_m, 0.0}); }
Eigen::Isometry3d trans_z(double z_m) { return pure_translation({0.0, 0.0, z_m}); }

Eigen::Isometry3d rot_x_transform(double alpha_rad) { return pure_rotation(rot_x(alpha_rad)); }
Eigen::Isometry3d rot_y_transform(double beta_rad) { return pure_rotation(rot_y(beta_rad)); }
Eigen::Isometry3d rot_z_transform(double gamma_rad) { return pure_rotation(rot_z(gamma_rad)); }

Eigen::Matrix3d rotation_from_euler(const EulerAngles& a) {
  return rot_z(a.gamma_rad) * rot_y(a.beta_rad) * rot_x(a.alpha_rad);
}

EulerAngles euler_from_rotation(const Eigen::Matrix3d& R) {
  // R = Rz(γ)Ry(β)Rx(α) has R(2,0) = −sin β, R(2,1) = cos β sin α,
  // R(2,2) = cos β cos α, R(1,0) = sin γ cos β, R(0,0) = cos γ cos β.
  const double cos_beta = std::hypot(R(2, 1), R(2, 2));
  EulerAngles out;
  out.beta_rad = std::atan2(-R(2, 0), cos_beta);
  // Below this, α and γ are no longer separable from the matrix in double
  // precision; the threshold is far below any angle a calibration produces.
  constexpr double kGimbalLock = 1e-12;
  if (cos_beta > kGimbalLock) {
    out.alpha_rad = std::atan2(R(2, 1), R(2, 2));
    out.gamma_rad = std::atan2(R(1, 0), R(0, 0));
  } else {
    // With α = 0: R(0,1) = −sin γ, R(1,1) = cos γ.
    out.alpha_rad = 0.0;
    out.gamma_rad = std::atan2(-R(0, 1), R(1, 1));
  }
  return out;
}

bool is_rotation(const Eigen::Matrix3d& R, double tolerance) {
  if (!all_finite(R)) return false;
  const double orthogonality = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orthogonality <= tolerance && std::abs(R.determinant() - 1.0) <= tolerance;
}

Eigen::Isometry3d make_transform(const Eigen::Matrix3d& R_a_b, const Eigen::Vector3d& t_a_b_m) {
  if (!t_a_b_m.allFinite()) {
    throw std::invalid_argument(fmt::format("make_transform: translation ({}, {}, {}) m is not finite",
                                            t_a_b_m.x(), t_a_b_m.y(), t_a_b_m.z()));
  }
  if (!is_rotation(R_a_b)) {
    throw std::invalid_argument(
        fmt::format("make_transform: matrix is not a proper rotation (|RᵀR − I|max = {:.3g}, det = {:.12g})",
                    (R_a_b.transpose() * R_a_b - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(),
                    R_a_b.determinant()));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_a_b;
  T.translation() = t_a_b_m;
  return T;
}

Eigen::Isometry3d transform_from_euler(const EulerAngles& angles, const Eigen::Vector3d& t_m) {
  if (!std::isfinite(angles.alpha_rad) || !std::isfinite(angles.beta_rad) ||
      !std::isfinite(angles.gamma_rad)) {
    throw std::invalid_argument(fmt::format("transform_from_euler: angles ({}, {}, {}) rad not finite",
                                            angles.alpha_rad, angles.beta_rad, angles.gamma_rad));
  }
  return make_transform(rotation_from_euler(angles), t_m);
}

Eigen::Matrix3d nearest_rotation(const Eigen::Matrix3d& M) {
  if (!all_finite(M)) throw std::invalid_argument("nearest_rotation: matrix has non-finite entries");
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d& s = svd.singularValues();
  // Rank ≥ 2 makes the det-corrected answer unique; relative to the largest
  // singular value so the test is scale-free.
  if (!(s(1) > 1e-9 * s(0))) {
    throw std::invalid_argument(fmt::format(
        "nearest_rotation: matrix has rank < 2 (singular values {:.3g}, {:.3g}, {:.3g})", s(0), s(1), s(2)));
  }
  const Eigen::Matrix3d& U = svd.matrixU();
  const Eigen::Matrix3d& V = svd.matrixV();
  // Eqn. A.19: flip the weakest direction if U·Vᵀ would be a reflection.
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  D(2, 2) = (U * V.transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  return U * D * V.transpose();
}

Eigen::Isometry3d pose_of_frame(const Frame& f) {
  if (!f.origin_m.allFinite()) throw std::invalid_argument("pose_of_frame: origin is not finite");
  Eigen::Matrix3d axes;
  axes.col(0) = f.x_axis;
  axes.col(1) = f.y_axis;
  axes.col(2) = f.z_axis;
  if (!all_finite(axes)) throw std::invalid_argument("pose_of_frame: axes are not finite");
  // Axes of very different lengths would weight the fit; the frame is defined
  // by their directions only.
  for (int i = 0; i < 3; ++i) {
    const double length = axes.col(i).norm();
    if (!(length > 0.0)) {
      throw std::invalid_argument(fmt::format("pose_of_frame: axis {} has zero length", "xyz"[i]));
    }
    axes.col(i) /= length;
  }
  if (axes.determinant() <= 0.0) {
    throw std::invalid_argument(
        fmt::format("pose_of_frame: axes are left-handed or coplanar (det = {:.3g})", axes.determinant()));
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = nearest_rotation(axes);
  T.translation() = f.origin_m;
  return T;
}

Eigen::Isometry3d relative_pose(const Frame& f0, const Frame& f1) {
  return pose_of_frame(f0).inverse(Eigen::Isometry) * pose_of_frame(f1);
}

}  // namespace tachy::geometry
