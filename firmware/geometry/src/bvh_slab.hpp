// SPDX-License-Identifier: Apache-2.0
// Internal to the geometry library: the ray–box (slab) tests of the Bvh
// traversal, and the directed rounding to float that keeps them conservative.
//
// A box test may report an overlap that is not there (the traversal then only
// visits a node too many), but it must never miss one: a box skipped while one
// of its triangles could still be hit is a ray slipping through the mesh.
//
// Two tests, for the same node layout (float child boxes, bvh.hpp):
// - SlabRayFloat, the fast path: four child boxes per step in single
//   precision. Conservative by construction: the ray origin is rounded
//   outwards per plane (towards the box for the entry plane, away from it for
//   the exit plane); the inverse direction is scaled by 1 − 2⁻²⁰ for entry
//   and 1 + 2⁻²⁰ for exit distances, where the subtraction, the product, the
//   reciprocal's rounding to float and the scaling itself move a distance by
//   at most about 4 units of float round-off (2.4·10⁻⁷) relative, so the
//   entry distance is a lower and the exit distance an upper bound (Ize 2013,
//   "Robust BVH Ray Traversal", enlarges only the exit, by 1 + 2γ₃; the entry
//   here is also the key a pending box is culled by); and the range bounds are
//   rounded outwards. Absolute errors below float's normal range (subnormal
//   differences, ~10⁻³⁸ m) are covered by the boxes' padding (bvh_build.cpp).
// - SlabRayDouble, for the rays the float test cannot take: a direction
//   component so small (but not zero) that its inverse would leave float's
//   range, or an origin beyond it. Two boxes per step in double, Ize's 1 + 2γ₃.
#pragma once

#include <Eigen/Core>
#include <array>
#include <bit>
#include <cstdint>
#include <cmath>
#include <cstring>
#include <limits>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace tachy::geometry::detail {

/// Nearest float at or below (above) x, so that a float bound contains the
/// double value it stands for. Inline bit arithmetic rather than
/// std::nextafter: the traversal rounds each ray's origin this way.
inline float float_at_or_below(double x) {
  constexpr float kMax = std::numeric_limits<float>::max();
  if (!(x >= -static_cast<double>(kMax))) {
    return std::isnan(x) ? std::numeric_limits<float>::quiet_NaN()
                         : -std::numeric_limits<float>::infinity();
  }
  if (x > static_cast<double>(kMax)) return kMax;
  const auto f = static_cast<float>(x);
  if (static_cast<double>(f) <= x) return f;
  // f > x ≥ −max, so f is finite and one step down is the float below x.
  if (f == 0.0f) return -std::numeric_limits<float>::denorm_min();
  const auto bits = std::bit_cast<std::uint32_t>(f);
  return std::bit_cast<float>(f > 0.0f ? bits - 1u : bits + 1u);
}

inline float float_at_or_above(double x) { return -float_at_or_below(-x); }

/// A float at or above x (side > 0) or at or below it (side < 0), a few ulps
/// out rather than the nearest, without a data-dependent branch: the
/// traversal rounds each ray's origin and range this way, and a branch per
/// coordinate that goes either way at random costs more than the test it
/// guards. Moving x out by 2⁻²² of itself before rounding to nearest (error
/// ≤ 2⁻²⁴ relative) lands on the right side; the 2⁻¹²⁶ covers x near 0.
/// Magnitudes beyond float's range give ±∞.
inline float float_outward(double x, double side) {
  const double moved = x + std::copysign(std::abs(x) * 0x1p-22 + 0x1p-126, side);
  // Just above float's largest value, rounding to nearest could come back
  // down to it, below x: go to infinity instead (a branch that never varies).
  constexpr double kLargest = std::numeric_limits<float>::max();
  if (!(std::abs(moved) < kLargest)) return static_cast<float>(std::copysign(HUGE_VAL, moved));
  return static_cast<float>(moved);
}

// Lane-wise IEEE vectors (GCC/Clang vector extension): SSE2 on x86-64, NEON
// on aarch64, scalar pairs elsewhere.
using Double2 = double __attribute__((vector_size(16)));
using Float2 = float __attribute__((vector_size(8)));
using Float4 = float __attribute__((vector_size(16)));

inline Double2 splat2(double x) { return Double2{x, x}; }
inline Float4 splat4(float x) { return Float4{x, x, x, x}; }

/// Four consecutive floats (the lanes of one bound of a node's children).
inline Float4 load4(const float* lanes) {
  Float4 v;
  std::memcpy(&v, lanes, sizeof v);
  return v;
}

/// Two consecutive floats, widened to double.
inline Double2 widen2(const float* lanes) {
#if defined(__SSE2__)
  // One 8-byte load and one conversion; the generic form costs five
  // instructions on x86-64, where 8-byte vectors have no register class.
  return _mm_cvtps_pd(_mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(lanes))));
#else
  Float2 narrow;
  std::memcpy(&narrow, lanes, sizeof narrow);
  return __builtin_convertvector(narrow, Double2);
#endif
}

/// Bit k set when lane k of t0 ≤ lane k of t1 (false for NaN).
inline unsigned overlap_bits(Float4 t0, Float4 t1) {
#if defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(t0, t1)));
#else
  const auto overlap = t0 <= t1;  // lanes all ones or zero
  return (overlap[0] != 0 ? 1u : 0u) | (overlap[1] != 0 ? 2u : 0u) |
         (overlap[2] != 0 ? 4u : 0u) | (overlap[3] != 0 ? 8u : 0u);
#endif
}

inline unsigned overlap_bits(Double2 t0, Double2 t1) {
#if defined(__SSE2__)
  return static_cast<unsigned>(_mm_movemask_pd(_mm_cmple_pd(t0, t1)));
#else
  const auto overlap = t0 <= t1;
  return (overlap[0] != 0 ? 1u : 0u) | (overlap[1] != 0 ? 2u : 0u);
#endif
}

/// The single-precision slab test. Node: any type with
/// `float bounds[2][3][4]`-shaped member `bounds` (side, axis, child).
class SlabRayFloat {
 public:
  /// Whether the float test is safe for this ray (local frame): every
  /// direction component zero or at least 2⁻⁴⁰ in magnitude (so its inverse
  /// stays finite and far from float's overflow), every origin coordinate
  /// within ±2¹⁰⁰.
  static bool accepts(const Eigen::Vector3d& origin_local, const Eigen::Vector3d& direction) {
    for (int i = 0; i < 3; ++i) {
      const double d = std::abs(direction[i]);
      if (d != 0.0 && d < 0x1p-40) return false;
      if (!(std::abs(origin_local[i]) <= 0x1p100)) return false;
    }
    return true;
  }

  SlabRayFloat(const Eigen::Vector3d& origin_local, const Eigen::Vector3d& direction,
               double t_min_m)
      : t_min_(float_outward(t_min_m, -1.0)) {
    for (int i = 0; i < 3; ++i) {
      // 1/±0 = ±∞ keeps the sign: a ray parallel to a slab gets ±∞ (or NaN
      // for a zero difference, which the min/max below ignore).
      const double inverse = 1.0 / direction[i];
      const auto inverse_f = static_cast<float>(inverse);
      inv_near_[i] = splat4(inverse_f * (1.0f - kMargin));
      inv_far_[i] = splat4(inverse_f * (1.0f + kMargin));
      // The entry plane is the minimum one for a forward component.
      const bool forward = !std::signbit(inverse);
      near_lanes_[i] = (forward ? 0 : 12) + 4 * i;
      far_lanes_[i] = (forward ? 12 : 0) + 4 * i;
      // The entry plane's distance shrinks when the origin moves into the
      // direction of travel, the exit plane's grows when it moves against it.
      const double o = origin_local[i];
      origin_near_[i] = splat4(float_outward(o, inverse));
      origin_far_[i] = splat4(float_outward(o, -inverse));
    }
  }

  /// Bit c set when the ray may overlap child box c within [t_min, t_max_m];
  /// t_entry_m[c] is then at most the ray's true entry distance into it.
  template <typename Node>
  unsigned hits(const Node& node, float t_max_m, std::array<double, 4>& t_entry_m) const {
    static_assert(sizeof(node.bounds) == 2 * 3 * 4 * sizeof(float), "bounds[side][axis][child]");
    const float* bounds = node.bounds[0][0].data();
    Float4 t0 = splat4(t_min_);
    Float4 t1 = splat4(t_max_m);
    for (int i = 0; i < 3; ++i) {
      const Float4 t_near = (load4(bounds + near_lanes_[i]) - origin_near_[i]) * inv_near_[i];
      const Float4 t_far = (load4(bounds + far_lanes_[i]) - origin_far_[i]) * inv_far_[i];
      // Written so that a NaN operand leaves t0/t1 unchanged.
      t0 = t_near > t0 ? t_near : t0;
      t1 = t_far < t1 ? t_far : t1;
    }
    for (int c = 0; c < 4; ++c) t_entry_m[c] = t0[c];
    return overlap_bits(t0, t1);
  }

  /// t_max as hits() takes it: rounded outwards.
  static float range_end(double t_max_m) { return float_outward(t_max_m, 1.0); }

 private:
  static constexpr float kMargin = 0x1p-20f;
  std::array<Float4, 3> origin_near_;
  std::array<Float4, 3> origin_far_;
  std::array<Float4, 3> inv_near_;
  std::array<Float4, 3> inv_far_;
  /// Offsets (in floats) of the entry and exit bounds of axis i in a node's bounds.
  std::array<int, 3> near_lanes_;
  std::array<int, 3> far_lanes_;
  float t_min_;
};

/// The double-precision slab test, two child boxes per step.
class SlabRayDouble {
 public:
  SlabRayDouble(const Eigen::Vector3d& origin_local, const Eigen::Vector3d& direction,
                double t_min_m)
      : t_min_(t_min_m) {
    for (int i = 0; i < 3; ++i) {
      const double inverse = 1.0 / direction[i];
      origin_[i] = splat2(origin_local[i]);
      inv_[i] = splat2(inverse);
      // Folding Ize's factor into the inverse keeps the same number of
      // roundings, so the exit distance stays conservative.
      inv_far_[i] = splat2(inverse * kRobustFar);
      near_side_[i] = std::signbit(inverse) ? 1 : 0;
    }
  }

  template <typename Node>
  unsigned hits(const Node& node, double t_max_m, std::array<double, 4>& t_entry_m) const {
    unsigned mask = 0;
    for (int half = 0; half < 2; ++half) {
      Double2 t0 = splat2(t_min_);
      Double2 t1 = splat2(t_max_m);
      for (int i = 0; i < 3; ++i) {
        const Double2 t_near =
            (widen2(&node.bounds[near_side_[i]][i][2 * half]) - origin_[i]) * inv_[i];
        const Double2 t_far =
            (widen2(&node.bounds[1 - near_side_[i]][i][2 * half]) - origin_[i]) * inv_far_[i];
        t0 = t_near > t0 ? t_near : t0;
        t1 = t_far < t1 ? t_far : t1;
      }
      std::memcpy(&t_entry_m[2 * half], &t0, sizeof t0);
      mask |= overlap_bits(t0, t1) << (2 * half);
    }
    return mask;
  }

  static double range_end(double t_max_m) { return t_max_m; }

 private:
  // Ize 2013: with every slab distance rounded, the far distance enlarged by
  // 1 + 2γ₃ (γₙ = nε/(1 − nε), ε = 2⁻⁵³) is never below the exact one.
  static constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() * 0.5;
  static constexpr double kGamma3 = 3.0 * kUnitRoundoff / (1.0 - 3.0 * kUnitRoundoff);
  static constexpr double kRobustFar = 1.0 + 2.0 * kGamma3;
  std::array<Double2, 3> origin_;
  std::array<Double2, 3> inv_;
  std::array<Double2, 3> inv_far_;
  std::array<int, 3> near_side_;
  double t_min_;
};

}  // namespace tachy::geometry::detail
