#pragma once
// SIMD lanes for per-contact arithmetic: `Lanes` holds one double per contact for as many contacts
// as the build's vector registers take (2 with the portable SSE2 build, 4 with AVX2, 8 with
// AVX-512; std::experimental::simd, GCC's libstdc++), `Vec3L` a 3-vector of them. The contact law
// (dem/contact_law.hpp) is written once for a scalar type S, double or Lanes, with the helpers
// below: the same source runs one contact (walls, diagnostics) or a group of contacts at once (the
// pair loop), and every lane does exactly the IEEE operations the scalar code does, in the same
// order, so both give the same bits (reductions as Eigen's on a Vector3d: (x + y) + z).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <experimental/simd>
#include <type_traits>

#include "core/geometry.hpp"

namespace gh {

namespace stdx = std::experimental;

using Lanes = stdx::native_simd<double>;
using LaneMask = Lanes::mask_type;
inline constexpr int kLanes = static_cast<int>(Lanes::size());

// Three components, each one Lanes; the subset of Eigen's Vector3d interface the law uses.
struct Vec3L {
  Lanes x, y, z;
  static Vec3L Zero() { return {Lanes(0.0), Lanes(0.0), Lanes(0.0)}; }
  Lanes dot(const Vec3L& o) const { return (x * o.x + y * o.y) + z * o.z; }
  Lanes squaredNorm() const { return (x * x + y * y) + z * z; }
  Vec3L cross(const Vec3L& o) const { return {y * o.z - z * o.y, z * o.x - x * o.z, x * o.y - y * o.x}; }
  Vec3L& operator+=(const Vec3L& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3L& operator-=(const Vec3L& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3L& operator*=(const Lanes& s) { x *= s; y *= s; z *= s; return *this; }
};
inline Vec3L operator+(const Vec3L& a, const Vec3L& b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3L operator-(const Vec3L& a, const Vec3L& b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3L operator*(const Lanes& s, const Vec3L& a) { return {s * a.x, s * a.y, s * a.z}; }
inline Vec3L operator*(double s, const Vec3L& a) { return Lanes(s) * a; }
inline Vec3L operator*(const Vec3L& a, double s) { return {a.x * s, a.y * s, a.z * s}; }
inline Vec3L operator/(const Vec3L& a, const Lanes& s) { return {a.x / s, a.y / s, a.z / s}; }

// The 3-vector and truth types of a scalar type: Vec3 and bool for double, Vec3L and LaneMask for Lanes.
template <class S>
using Vec3Of = std::conditional_t<std::is_same_v<S, double>, Vec3, Vec3L>;
template <class S>
using MaskOf = std::conditional_t<std::is_same_v<S, double>, bool, LaneMask>;

// select(m, a, b): a where m holds, else b (a branch for one contact, a blend for lanes). Both
// operands are computed; the one not chosen may be inf or NaN and is dropped.
inline double select(bool m, double a, double b) { return m ? a : b; }
inline Vec3 select(bool m, const Vec3& a, const Vec3& b) { return m ? a : b; }
inline Lanes select(const LaneMask& m, const Lanes& a, const Lanes& b) {
  Lanes r = b;
  stdx::where(m, r) = a;
  return r;
}
inline Vec3L select(const LaneMask& m, const Vec3L& a, const Vec3L& b) { return {select(m, a.x, b.x), select(m, a.y, b.y), select(m, a.z, b.z)}; }

inline double lane_sqrt(double a) { return std::sqrt(a); }
inline Lanes lane_sqrt(const Lanes& a) { return stdx::sqrt(a); }
inline double lane_abs(double a) { return std::abs(a); }
inline Lanes lane_abs(const Lanes& a) { return stdx::abs(a); }
inline double lane_min(double a, double b) { return std::min(a, b); }
inline Lanes lane_min(const Lanes& a, const Lanes& b) { return stdx::min(a, b); }
inline double lane_copysign(double a, double b) { return std::copysign(a, b); }
inline Lanes lane_copysign(const Lanes& a, const Lanes& b) { return stdx::copysign(a, b); }

// One lane of each component as a Vec3; one contact's slot of a Vec3L.
inline Vec3 lane(const Vec3L& v, int l) { return {v.x[l], v.y[l], v.z[l]}; }

// Column idx[l] of a 3 × N array in lane l.
template <class Array>
inline Vec3L gather(const Array& a, const std::int32_t* idx) {
  return {Lanes([&](auto l) { return a(0, idx[l]); }), Lanes([&](auto l) { return a(1, idx[l]); }),
          Lanes([&](auto l) { return a(2, idx[l]); })};
}
template <class Vector>
inline Lanes gather_scalar(const Vector& a, const std::int32_t* idx) {
  return Lanes([&](auto l) { return a[idx[l]]; });
}

}  // namespace gh
