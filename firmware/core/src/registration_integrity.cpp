// SPDX-License-Identifier: Apache-2.0
#include "tachy/core/registration_integrity.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <boost/math/distributions/normal.hpp>
#include <cmath>
#include <limits>
#include <map>
#include <vector>

#include "tachy/geometry/ray.hpp"
#include "tachy/geometry/spherical.hpp"

namespace tachy::core {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Two-sided standard normal quantile: |z| exceeds it with probability alpha.
double two_sided_normal_quantile(double alpha) {
  const boost::math::normal standard;
  return boost::math::quantile(boost::math::complement(standard, alpha / 2));
}

/// Covariance of a shot's point (instrument frame, m²): Hz, V and distance σ
/// through eqn. 4.4 (numerical Jacobian of the one polar converter).
Matrix3d shot_covariance(const SensorUncertainty& sensor, const Vector3d& p_instrument) {
  const geometry::Polar polar = geometry::polar_from_xyz(p_instrument);
  const std::array<double, 3> sigma{sensor.angle_sigma_rad, sensor.angle_sigma_rad,
                                    sensor.distance_sigma_m(polar.distance_m)};
  constexpr double kStep = 1e-6;  // rad or m: far below any σ, far above rounding at room scale
  Matrix3d cov = Matrix3d::Zero();
  for (int k = 0; k < 3; ++k) {
    geometry::Polar plus = polar, minus = polar;
    double* const plus_value = k == 0 ? &plus.hz_rad : k == 1 ? &plus.v_rad : &plus.distance_m;
    double* const minus_value = k == 0 ? &minus.hz_rad : k == 1 ? &minus.v_rad : &minus.distance_m;
    *plus_value += kStep;
    *minus_value -= kStep;
    const Vector3d column = (geometry::xyz_from_polar(plus) - geometry::xyz_from_polar(minus)) / (2 * kStep);
    cov += sigma[static_cast<std::size_t>(k)] * sigma[static_cast<std::size_t>(k)] * column * column.transpose();
  }
  return cov;
}

/// The variance factor test on normalised residuals: value σ₀/σ, limit of
/// sigma0_ratio_limit. A non-positive redundancy gives NaN (the check fails:
/// nothing is left to test the model with).
void sigma0_check(Integrity& out, std::string name, double normalised_ss, double redundancy, double alpha,
                  std::string what) {
  const bool testable = redundancy > 0.0;
  const double ratio = testable ? std::sqrt(normalised_ss / redundancy) : kNaN;
  const double limit = testable ? sigma0_ratio_limit(alpha, redundancy) : kNaN;
  out.check(std::move(name), ratio, CheckBound::at_most, limit, "",
            fmt::format("variance factor test of {}: sqrt(chi2_(1-{:g})({:.1f}) / {:.1f}), a-priori sigma of each "
                        "shot on its surface normal with the CAD's stated deviation",
                        what, alpha, redundancy, redundancy));
}

void sight_check(Integrity& out, std::size_t blocked, std::size_t points, double margin_m) {
  out.check("blocked_sight_lines", static_cast<double>(blocked), CheckBound::at_most, 0.0, "",
            fmt::format("of {} points, those whose sight line from the station crosses a CAD surface more than "
                        "{:.2f} m before the point: a measured point cannot lie behind a wall",
                        points, margin_m));
}

/// Covariance of a fitted plane's unit normal (instrument frame): σ² times the
/// inverse scatter of its points within the plane (σ the RMS a-priori σ of
/// the points along the normal).
Matrix3d plane_normal_covariance(std::span<const Vector3d> points, const Vector3d& normal, double sigma_m) {
  Vector3d centre = Vector3d::Zero();
  for (const auto& p : points) centre += p;
  centre /= static_cast<double>(points.size());
  Matrix3d scatter = Matrix3d::Zero();
  for (const auto& p : points) scatter += (p - centre) * (p - centre).transpose();
  // Restrict to the plane: project out the normal, then invert on the two
  // in-plane directions.
  const Matrix3d in_plane = Matrix3d::Identity() - normal * normal.transpose();
  const Eigen::SelfAdjointEigenSolver<Matrix3d> eig(in_plane * scatter * in_plane);
  Matrix3d cov = Matrix3d::Zero();
  for (int k = 1; k < 3; ++k) {  // the two largest eigenvalues; the smallest is the normal's (≈ 0)
    const double lambda = eig.eigenvalues()(k);
    if (!(lambda > 0.0)) return Matrix3d::Constant(std::numeric_limits<double>::infinity());
    cov += eig.eigenvectors().col(k) * eig.eigenvectors().col(k).transpose() / lambda;
  }
  return sigma_m * sigma_m * cov;
}

}  // namespace

double normal_sigma_m(const SensorUncertainty& sensor, double model_sigma_m, const Vector3d& p_instrument,
                      const Vector3d& normal_instrument) {
  const double shot = normal_instrument.dot(shot_covariance(sensor, p_instrument) * normal_instrument);
  return std::sqrt(std::max(0.0, shot) + model_sigma_m * model_sigma_m);
}

std::size_t blocked_sight_lines(const CadModel& cad, const Vector3d& station_cad, std::span<const Vector3d> points_cad,
                                double margin_m) {
  std::size_t blocked = 0;
  for (const auto& p : points_cad) {
    const Vector3d towards = p - station_cad;
    const double length = towards.norm();
    if (!(length > margin_m)) continue;  // closer than the margin: nothing to test
    const Vector3d end = station_cad + towards * ((length - margin_m) / length);
    const auto hit = cad.bvh().intersect(geometry::make_segment_ray(station_cad, end));
    if (!hit) continue;
    // A point seen at a grazing angle may lie a little behind its own
    // surface (noise, as-built): a hit on a surface whose plane the point
    // lies on (within the margin) does not block it.
    const Vector3d at = station_cad + towards * (hit->t_m / length);
    if (std::abs(cad.mesh().normal(hit->triangle).dot(p - at)) > margin_m) ++blocked;
  }
  return blocked;
}

Integrity corner_registration_integrity(const CadModel& cad, const CadCorner& cad_corner, const PoseEstimate& pose,
                                        const std::array<std::vector<Vector3d>, 3>& on_plane,
                                        std::span<const Vector3d> scan_points, const RegistrationIntegrityOptions& o) {
  Integrity out;
  const double z = two_sided_normal_quantile(o.false_alarm_rate);
  const Eigen::Isometry3d& T = pose.T_cad_instrument;
  const auto& polygons = cad.polygons().polygons;

  std::size_t fewest = std::numeric_limits<std::size_t>::max();
  for (const auto& list : on_plane) fewest = std::min(fewest, list.size());
  out.check("plane_points", static_cast<double>(fewest), CheckBound::at_least, static_cast<double>(o.min_plane_points),
            "", "fewest points of a corner plane in the corner fit: three define the plane, a fourth tests it");

  // Per plane: the CAD plane it is matched to, the plane fitted again from
  // its points (instrument frame), that normal's covariance, and the
  // residuals on the CAD plane under the pose.
  std::array<geometry::Plane, 3> cad_planes;
  std::array<Vector3d, 3> normals;
  std::array<Matrix3d, 3> normal_cov;
  double normalised_ss = 0.0;
  std::size_t residuals = 0;
  for (std::size_t k = 0; k < 3; ++k) {
    cad_planes[k] = polygons[cad_corner.polygons[k]].plane;
    const Vector3d n_instrument = T.linear().transpose() * cad_planes[k].normal;
    double ss_sigma = 0.0;
    for (const auto& p : on_plane[k]) {
      const double sigma = normal_sigma_m(o.sensor, o.model_sigma_m, p, n_instrument);
      const double r = cad_planes[k].signed_distance_m(T * p);
      normalised_ss += (r / sigma) * (r / sigma);
      ss_sigma += sigma * sigma;
      ++residuals;
    }
    const auto fit = geometry::fit_plane(on_plane[k]);
    if (!fit) {
      normals[k] = n_instrument;
      normal_cov[k] = Matrix3d::Constant(std::numeric_limits<double>::infinity());
      continue;
    }
    normals[k] = fit->plane.normal.dot(n_instrument) < 0 ? Vector3d(-fit->plane.normal) : fit->plane.normal;
    const double rms_sigma = std::sqrt(ss_sigma / static_cast<double>(on_plane[k].size()));
    normal_cov[k] = plane_normal_covariance(on_plane[k], normals[k], rms_sigma);
  }

  // The measured planes must meet at the CAD corner's angles: a plane of an
  // occluder (a pillar's side seen through the scan) is seldom at them.
  double worst_excess = -std::numeric_limits<double>::infinity();
  double worst_value = kNaN, worst_limit = kNaN;
  for (std::size_t a = 0; a < 3; ++a) {
    for (std::size_t b = a + 1; b < 3; ++b) {
      const Vector3d& na = normals[a];
      const Vector3d& nb = normals[b];
      const double value = std::abs(std::abs(na.dot(nb)) - std::abs(cad_planes[a].normal.dot(cad_planes[b].normal)));
      const double sigma = std::sqrt(std::max(0.0, nb.dot(normal_cov[a] * nb) + na.dot(normal_cov[b] * na)));
      const double limit = z * sigma;
      if (!std::isfinite(limit)) {  // a normal that is not determined: the check fails
        worst_value = kNaN;
        worst_excess = std::numeric_limits<double>::infinity();
      } else if (value - limit > worst_excess) {
        worst_excess = value - limit;
        worst_value = value;
        worst_limit = limit;
      }
    }
  }
  out.check("plane_orthogonality", worst_value, CheckBound::at_most, worst_limit, "",
            fmt::format("largest difference of |ni.nj| between measured and CAD corner planes against {:.2f} sigma "
                        "(alpha {:g}, two-sided) of the measured normals",
                        z, o.false_alarm_rate));

  const double dim = pose.dof == PoseDof::k6 ? 6.0 : 4.0;
  sigma0_check(out, "corner_fit_sigma0_ratio", normalised_ss, static_cast<double>(residuals) - dim, o.false_alarm_rate,
               "the scan's plane inliers on the CAD corner's planes");

  if (pose.dof == PoseDof::k4) {
    // A 4-DoF pose assumes a levelled instrument: the measured z plane must
    // lie at the CAD z plane's angle to the vertical.
    const Vector3d up = Vector3d::UnitZ();
    const double measured_angle = std::acos(std::min(1.0, std::abs(normals[2].dot(up))));
    const double cad_angle = std::acos(std::min(1.0, std::abs(cad_planes[2].normal.dot(up))));
    const double sigma = std::sqrt(std::max(0.0, normal_cov[2].trace()));
    out.check("tilt_rad", std::abs(measured_angle - cad_angle), CheckBound::at_most, z * sigma + o.tolerance_rad, "rad",
              fmt::format("measured z plane against the vertical, beyond the CAD's: {:.2f} sigma of its normal plus "
                          "the {:g} rad a levelled 4-DoF pose may ignore",
                          z, o.tolerance_rad));
  }

  std::vector<Vector3d> inliers_cad;
  for (const auto& list : on_plane) {
    for (const auto& p : list) inliers_cad.push_back(T * p);
  }
  sight_check(out, blocked_sight_lines(cad, T.translation(), inliers_cad, o.sight_margin_m), inliers_cad.size(),
              o.sight_margin_m);

  // Every point of the scan, not only the three planes' inliers, must lie on
  // the model under the pose: a corner matched to the wrong place (a
  // pillar's corner with the ceiling) leaves the rest of the scan in the air.
  std::size_t off_model = 0;
  for (const auto& p : scan_points) {
    if (!cad.bvh().closest_point(T * p, o.off_model_m)) ++off_model;
  }
  out.check("off_model_fraction",
            scan_points.empty() ? kNaN : static_cast<double>(off_model) / static_cast<double>(scan_points.size()),
            CheckBound::at_most, o.max_off_model_fraction, "",
            fmt::format("share of the scan's points farther than {:.3f} m from every CAD surface under the pose; the "
                        "scan may see up to a quarter of things the CAD lacks (stated tolerance)",
                        o.off_model_m));
  return out;
}

Integrity refine_integrity(const CadModel& cad, const IcpResult& icp, const RegistrationIntegrityOptions& o) {
  Integrity out;
  const double z = two_sided_normal_quantile(o.false_alarm_rate);
  out.check("converged", icp.converged ? 1.0 : 0.0, CheckBound::at_least, 1.0, "",
            fmt::format("ICP's update fell below its tolerances within {} iterations (1: yes)", icp.iterations));

  const int dim = icp.dof == PoseDof::k6 ? 6 : 4;
  const Eigen::Isometry3d& T = icp.T_cad_instrument;
  const Vector3d s = T.translation();
  Eigen::MatrixXd normal = Eigen::MatrixXd::Zero(dim, dim);
  double normalised_ss = 0.0, weight_sum = 0.0;
  std::vector<Vector3d> kept_cad;
  for (const auto& smp : icp.samples) {
    if (smp.rejected || smp.normal_cad.isZero()) continue;
    const double sigma = normal_sigma_m(o.sensor, o.model_sigma_m, smp.p_instrument, T.linear().transpose() * smp.normal_cad);
    const Vector3d arm = (smp.p_cad - s).cross(smp.normal_cad);
    Eigen::VectorXd j(dim);
    if (dim == 6) {
      j << arm, smp.normal_cad;
    } else {
      j << arm.z(), smp.normal_cad;
    }
    normal += smp.weight / (sigma * sigma) * j * j.transpose();
    normalised_ss += smp.weight * (smp.residual_m / sigma) * (smp.residual_m / sigma);
    weight_sum += smp.weight;
    kept_cad.push_back(smp.p_cad);
  }
  sigma0_check(out, "sigma0_ratio", normalised_ss, weight_sum - dim, o.false_alarm_rate,
               "the ICP's weighted point-to-plane residuals");

  const double samples = static_cast<double>(icp.samples.size());
  out.check("rejected_fraction", samples > 0 ? static_cast<double>(icp.rejected) / samples : kNaN, CheckBound::at_most,
            o.max_rejected_fraction, "",
            "share of samples the robust loss rejected: the samples are planned away from edges on surfaces the "
            "coarse pose shows; beyond a quarter the pose or the model is in doubt (stated tolerance)");

  // The geometry: whether the samples constrain every parameter (the
  // normal matrix JᵀWJ with W = w/σ², its columns scaled to unit diagonal so
  // that rotations and translations compare), and whether the pose's stated
  // σ (the ICP's covariance) is within the tolerance.
  const Eigen::VectorXd diagonal = normal.diagonal();
  double condition = std::numeric_limits<double>::infinity();
  if ((diagonal.array() > 0.0).all()) {
    const Eigen::VectorXd scale = diagonal.cwiseSqrt().cwiseInverse();
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(scale.asDiagonal() * normal * scale.asDiagonal());
    if (eig.eigenvalues().minCoeff() > 0.0) condition = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  }
  out.check("normal_condition", condition, CheckBound::at_most, 1.0 / std::sqrt(std::numeric_limits<double>::epsilon()),
            "", "condition of the normal matrix JtWJ, columns scaled to unit diagonal: beyond 1/sqrt(eps) the "
                "solution loses half its digits (a parameter is unconstrained)");
  out.check("position_sigma_m", icp.position_sigma_m.maxCoeff(), CheckBound::at_most, o.tolerance_m / z, "m",
            fmt::format("largest stated sigma of the station position: {:.2f} sigma (alpha {:g}, two-sided) within "
                        "the {:g} m tolerance",
                        z, o.false_alarm_rate, o.tolerance_m));
  out.check("rotation_sigma_rad", icp.rotation_sigma_rad.maxCoeff(), CheckBound::at_most, o.tolerance_rad / z, "rad",
            fmt::format("largest stated sigma of the rotation: {:.2f} sigma (alpha {:g}, two-sided) within the {:g} "
                        "rad tolerance",
                        z, o.false_alarm_rate, o.tolerance_rad));
  sight_check(out, blocked_sight_lines(cad, s, kept_cad, o.sight_margin_m), kept_cad.size(), o.sight_margin_m);
  return out;
}

Integrity point_pairs_integrity(const CadModel* cad, const PoseEstimate& pose, std::span<const Vector3d> p_instrument,
                                std::span<const Vector3d> p_cad, const RegistrationIntegrityOptions& o) {
  Integrity out;
  const Eigen::Isometry3d& T = pose.T_cad_instrument;
  double normalised_ss = 0.0;
  for (std::size_t i = 0; i < p_instrument.size() && i < p_cad.size(); ++i) {
    const Matrix3d cov = T.linear() * shot_covariance(o.sensor, p_instrument[i]) * T.linear().transpose() +
                         o.point_sigma_m * o.point_sigma_m * Matrix3d::Identity();
    const Vector3d e = T * p_instrument[i] - p_cad[i];
    normalised_ss += e.dot(cov.ldlt().solve(e));
  }
  const double dim = pose.dof == PoseDof::k6 ? 6.0 : 4.0;
  sigma0_check(out, "sigma0_ratio", normalised_ss, 3.0 * static_cast<double>(p_cad.size()) - dim, o.false_alarm_rate,
               fmt::format("the pairs' 3-D residuals (shot covariance plus {:g} m per axis for picking and aiming)",
                           o.point_sigma_m));
  if (cad != nullptr) {
    std::vector<Vector3d> measured_cad;
    for (const auto& p : p_instrument) measured_cad.push_back(T * p);
    sight_check(out, blocked_sight_lines(*cad, T.translation(), measured_cad, o.sight_margin_m), measured_cad.size(),
                o.sight_margin_m);
  }
  return out;
}

std::string registration_advice(const Integrity& integrity) {
  static const std::map<std::string, std::string, std::less<>> kAdvice{
      {"plane_points",
       "the scan saw too little of one corner plane: aim at the corner itself, with more points or a larger radius_rad"},
      {"plane_orthogonality",
       "the scanned planes do not meet like the CAD corner's: something stands in front of the corner (a pillar, "
       "furniture) or the CAD corner is another one; register on another corner"},
      {"corner_fit_sigma0_ratio",
       "the scan does not fit the CAD corner within the instrument's sigma: register on another corner, or check the "
       "CAD model (units, as-built changes)"},
      {"off_model_fraction",
       "much of the corner scan lies off the CAD model under the pose: the corner was matched to the wrong place; "
       "register on another corner, or check the CAD model"},
      {"tilt_rad", "the instrument is not levelled or the z plane is not the ceiling or floor: level it or use dof 6dof"},
      {"blocked_sight_lines",
       "the pose puts measured points behind CAD surfaces, so it is wrong: register from another corner or check the "
       "CAD model"},
      {"converged",
       "ICP did not converge: the coarse pose is too far off; register the coarse pose again (another corner) or "
       "retry with other samples (retries)"},
      {"sigma0_ratio",
       "the residuals exceed the instrument's sigma: the pose or the CAD model is wrong (check its units and "
       "as-built changes), or a pair/sample is mismatched; retry with other samples or another coarse pose"},
      {"rejected_fraction",
       "many samples missed the CAD surfaces: the coarse pose is off or the model lacks parts of the room; retry "
       "with more samples or another coarse registration"},
      {"normal_condition",
       "the samples do not constrain every pose parameter: more samples, or a station that sees more surfaces"},
      {"position_sigma_m",
       "the samples do not constrain every pose parameter: more samples, or a station that sees more surfaces"},
      {"rotation_sigma_rad",
       "the samples do not constrain every pose parameter: more samples, or a station that sees more surfaces"},
  };
  std::vector<std::string> sentences;
  for (const auto* c : integrity.failures()) {
    const auto dot = c->name.rfind('.');
    const std::string base = dot == std::string::npos ? c->name : c->name.substr(dot + 1);
    const auto it = kAdvice.find(base);
    const std::string sentence = it != kAdvice.end() ? it->second : "check the CAD model and register again";
    if (std::find(sentences.begin(), sentences.end(), sentence) == sentences.end()) sentences.push_back(sentence);
  }
  std::string out;
  for (const auto& s : sentences) out += (out.empty() ? "" : "; ") + s;
  return out;
}

}  // namespace tachy::core
