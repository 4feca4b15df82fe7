// SPDX-License-Identifier: Apache-2.0
#include "tachy/geometry/circle_fit.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>

#include "tachy/geometry/plane_fit.hpp"

namespace tachy::geometry {
namespace {

using Points2 = Eigen::Matrix<double, Eigen::Dynamic, 2>;

struct Circle2 {
  Eigen::Vector2d centre;
  double radius;
};

double geometric_cost(const Points2& uv, const Circle2& c) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < uv.rows(); ++i) {
    const double e = (uv.row(i).transpose() - c.centre).norm() - c.radius;
    sum += e * e;
  }
  return sum;
}

// Gauss–Newton on eᵢ = ‖uᵢ − c‖ − r, in normalised coordinates (extent ~1),
// started from the algebraic circle, which is close for any usable data.
Circle2 refine_geometric(const Points2& uv, Circle2 c) {
  constexpr int kMaxIterations = 50;
  constexpr double kStepTolerance = 1e-15;
  double cost = geometric_cost(uv, c);
  const Eigen::Index n = uv.rows();
  Eigen::MatrixX3d jacobian(n, 3);
  Eigen::VectorXd residual(n);
  for (int it = 0; it < kMaxIterations; ++it) {
    for (Eigen::Index i = 0; i < n; ++i) {
      const Eigen::Vector2d d = uv.row(i).transpose() - c.centre;
      const double dist = d.norm();
      residual(i) = dist - c.radius;
      if (dist > 0.0) {
        jacobian.row(i) << -d.x() / dist, -d.y() / dist, -1.0;
      } else {
        jacobian.row(i) << 0.0, 0.0, -1.0;  // a point at the centre only constrains r
      }
    }
    const Eigen::Vector3d step = jacobian.colPivHouseholderQr().solve(-residual);
    const Circle2 next{c.centre + step.head<2>(), c.radius + step(2)};
    const double next_cost = geometric_cost(uv, next);
    if (!(next_cost <= cost)) break;  // also stops on NaN
    c = next;
    cost = next_cost;
    if (step.norm() < kStepTolerance) break;
  }
  return c;
}

}  // namespace

FitResult<CircleFit> fit_circle(std::span<const Eigen::Vector3d> points, const CircleFitOptions& options) {
  if (points.empty()) return FitError{FitErrc::kEmptyInput, "fit_circle: no points"};
  if (points.size() < 3) {
    return FitError{FitErrc::kTooFewPoints,
                    fmt::format("fit_circle: a circle needs at least 3 points, got {}", points.size())};
  }
  if (options.orientation == CircleOrientation::kReference &&
      (!options.reference.allFinite() || options.reference.norm() == 0.0)) {
    return FitError{FitErrc::kInvalidArgument, "fit_circle: the reference direction must be finite and non-zero"};
  }
  auto plane_fit = fit_plane(points);
  if (!plane_fit) {
    FitError e = plane_fit.error();
    e.message = "fit_circle: " + e.message;
    return e;
  }
  const Eigen::Matrix3d& basis = plane_fit->basis;
  const Eigen::Vector3d& centroid = plane_fit->plane.point;

  // In-plane coordinates (eqn. 3.8), normalised like eqn. A.14 so the linear
  // system's columns [2u 2v 1] are of comparable size.
  const auto n = static_cast<Eigen::Index>(points.size());
  Points2 uv(n, 2);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3d d = points[static_cast<std::size_t>(i)] - centroid;
    uv.row(i) << basis.col(0).dot(d), basis.col(1).dot(d);
  }
  const double k = uv.cwiseAbs().maxCoeff();
  uv /= k;

  // Eqns. 3.10–3.12: 2u·c₁ + 2v·c₂ + k₃ = u² + v², solved by SVD.
  // Dynamic columns: Eigen computes thin U and V only for those.
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    a.row(i) << 2.0 * uv(i, 0), 2.0 * uv(i, 1), 1.0;
    b(i) = uv.row(i).squaredNorm();
  }
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(a, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Eigen::Vector3d s = svd.singularValues();
  if (s(2) <= kDegenerateSpreadRatio * s(0)) {
    return FitError{FitErrc::kCollinearPoints,
                    fmt::format("fit_circle: the {} points lie on a line in their plane, no circle", n)};
  }
  const Eigen::Vector3d x = svd.solve(b);
  const double r_sq = x(2) + x(0) * x(0) + x(1) * x(1);  // eqn. 3.13
  Circle2 circle{{x(0), x(1)}, std::sqrt(std::max(r_sq, 0.0))};
  if (options.geometric_refinement) circle = refine_geometric(uv, circle);

  CircleFit fit;
  fit.circle.centre = centroid + k * (basis.col(0) * circle.centre.x() + basis.col(1) * circle.centre.y());
  fit.circle.radius_m = k * circle.radius;
  Eigen::Vector3d normal = basis.col(2);

  // Sign of the normal (eqn. 3.14).
  double score = 0.0;
  double magnitude = 0.0;
  if (options.orientation == CircleOrientation::kPointOrder) {
    for (std::size_t i = 0; i + 1 < points.size(); ++i) {
      const double turn =
          (points[i] - fit.circle.centre).cross(points[i + 1] - fit.circle.centre).dot(normal);
      score += turn;
      magnitude += std::abs(turn);
    }
  } else {
    score = options.reference.normalized().dot(normal);
    magnitude = 1.0;
  }
  // Nearly cancelling turns mean the order does not describe one rotation sense.
  if (!(std::abs(score) > kDegenerateSpreadRatio * magnitude)) {
    return FitError{FitErrc::kAmbiguousOrientation,
                    options.orientation == CircleOrientation::kPointOrder
                        ? "fit_circle: the point order turns both ways about the axis, the normal's sign is undecided"
                        : "fit_circle: the reference direction is perpendicular to the circle's normal"};
  }
  if (score < 0.0) normal = -normal;
  fit.circle.normal = normal;

  fit.residuals_m.reserve(points.size());
  fit.radial_residuals_m.reserve(points.size());
  fit.out_of_plane_residuals_m.reserve(points.size());
  double sum_sq = 0.0;
  for (const auto& p : points) {
    const Eigen::Vector3d d = p - fit.circle.centre;
    const double h = normal.dot(d);
    const double radial = (d - h * normal).norm() - fit.circle.radius_m;
    const double r = std::hypot(h, radial);
    fit.out_of_plane_residuals_m.push_back(h);
    fit.radial_residuals_m.push_back(radial);
    fit.residuals_m.push_back(r);
    sum_sq += r * r;
    fit.max_residual_m = std::max(fit.max_residual_m, r);
  }
  fit.rms_m = std::sqrt(sum_sq / static_cast<double>(points.size()));
  return fit;
}

}  // namespace tachy::geometry
