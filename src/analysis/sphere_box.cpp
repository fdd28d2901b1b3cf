#include "analysis/sphere_box.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace gh::analysis {

namespace {

constexpr double kPi = std::numbers::pi;

// The antiderivatives below are written with q_k = sqrt(1 - k² - z²) passed in, and every arcsine as
// an atan2 of (opposite, adjacent): asin(k/ρ) = atan2(k, q_k) and asin(z/m_k) = atan2(z, q_k). At the
// top of the integration q_k is known exactly (q_a = b, q_b = a), which avoids the sqrt(ε) loss that
// asin(1 - ε) would cause when the section shrinks to a point.

// Antiderivative in z of (1 - z²)·asin(k / sqrt(1 - z²)) for the unit ball, 0 <= k < 1, valid while
// z² <= 1 - k². Obtained by parts; the remaining integral splits into elementary pieces (docs/analysis.md).
double asin_term(double k, double z, double q) {
  if (k == 0.0) return 0.0;
  const double m2 = 1.0 - k * k;
  const double by_parts = (z - z * z * z / 3.0) * std::atan2(k, q);
  const double rest = k * ((m2 / 6.0 - 2.0 / 3.0) * std::atan2(z, q) - z / 6.0 * q) + 2.0 / 3.0 * std::atan2(k * z, q);
  return by_parts - rest;
}

// Antiderivative in z of sqrt(1 - k² - z²) (area under a circle of radius sqrt(1 - k²)).
double chord_term(double k, double z, double q) { return 0.5 * (z * q + (1.0 - k * k) * std::atan2(z, q)); }

// Antiderivative in z of the area of the disc section {x >= a, y >= b, x² + y² <= 1 - z²}, a, b >= 0.
// That area is ½ρ²(π/2 - asin(a/ρ) - asin(b/ρ)) - ½(a·sqrt(ρ²-a²) + b·sqrt(ρ²-b²)) + a·b.
double corner_antiderivative(double a, double b, double z, double qa, double qb) {
  return kPi / 4.0 * (z - z * z * z / 3.0) - 0.5 * (asin_term(a, z, qa) + asin_term(b, z, qb)) -
         0.5 * (a * chord_term(a, z, qa) + b * chord_term(b, z, qb)) + a * b * z;
}

// sqrt(1 - k² - z²), with 1 - k² formed as (1 - k)(1 + k) to keep the digits of a near-unit k.
double circle_height(double k, double z) { return std::sqrt(std::max(std::fma(-z, z, (1.0 - k) * (1.0 + k)), 0.0)); }

// Unit ball ∩ {x >= a, y >= b, z >= c} with a, b, c >= 0: integrate the disc section over z from c to
// the height where the section vanishes.
double positive_corner(double a, double b, double c) {
  if (a * a + b * b + c * c >= 1.0) return 0.0;
  const double z_top = circle_height(a, b);
  return corner_antiderivative(a, b, z_top, b, a) -
         corner_antiderivative(a, b, c, circle_height(a, c), circle_height(b, c));
}

// Reduces any bounds to non-negative ones with the ball's mirror symmetries:
//   a <= -1: no bound, and the region is twice its half with a = 0;
//   -1 < a < 0: {x >= a} = everything minus the mirror image of {x >= -a}.
double corner_region(std::array<double, 3> t) {
  for (double v : t)
    if (v >= 1.0) return 0.0;
  for (int i = 0; i < 3; ++i) {
    if (t[i] <= -1.0) {
      auto half = t;
      half[i] = 0.0;
      return 2.0 * corner_region(half);
    }
    if (t[i] < 0.0) {
      auto unbounded = t;
      unbounded[i] = -1.0;
      auto mirrored = t;
      mirrored[i] = -t[i];
      return corner_region(unbounded) - corner_region(mirrored);
    }
  }
  return positive_corner(t[0], t[1], t[2]);
}

}  // namespace

double unit_ball_corner_region(double a, double b, double c) { return corner_region({a, b, c}); }

double sphere_box_volume(const Vec3& centre, double radius, const Box& box) {
  if (!(radius > 0.0) || !box.valid()) return 0.0;
  const Vec3 lo = (box.lo - centre) / radius;  // box in units of the radius, sphere at the origin
  const Vec3 hi = (box.hi - centre) / radius;
  if ((hi.array() <= -1.0).any() || (lo.array() >= 1.0).any()) return 0.0;  // no overlap along an axis
  const double r3 = radius * radius * radius;
  if ((lo.array() <= -1.0).all() && (hi.array() >= 1.0).all()) return 4.0 / 3.0 * kPi * r3;  // inside
  // The indicator of [lo, hi] along each axis is H(x - lo) - H(x - hi); an upper face beyond the ball
  // contributes nothing, so only faces that cut the ball produce terms.
  double sum = 0.0;
  for (int mask = 0; mask < 8; ++mask) {
    std::array<double, 3> t{};
    int sign = 1;
    bool skip = false;
    for (int axis = 0; axis < 3; ++axis) {
      const bool upper = (mask >> axis) & 1;
      if (upper) {
        if (hi(axis) >= 1.0) { skip = true; break; }
        t[axis] = hi(axis);
        sign = -sign;
      } else {
        t[axis] = std::max(lo(axis), -1.0);
      }
    }
    if (!skip) sum += sign * corner_region(t);
  }
  return std::max(sum, 0.0) * r3;
}

namespace {
// ∫_{-1}^{u} sqrt(1 − t²) dt for u in [−1, 1]: the unit disc's area left of x = u, halved.
double half_disc_left_of(double u) { return 0.5 * (u * std::sqrt(std::max(0.0, 1.0 - u * u)) + std::asin(u)) + 0.25 * kPi; }
}  // namespace

double unit_disc_corner_region(double a, double b) {
  if (a >= 1.0 || b >= 1.0) return 0.0;
  a = std::max(a, -1.0), b = std::max(b, -1.0);
  // Over x in [a, 1] the column of the disc is [−h, h], h = sqrt(1 − x²); the part above y = b is
  // h − b long where h > |b| (|x| < c, c = sqrt(1 − b²)) and, for b < 0, the whole 2h elsewhere.
  const double c = std::sqrt(1.0 - b * b);
  const double lo = std::max(a, -c), hi = c;
  const double middle = lo < hi ? half_disc_left_of(hi) - half_disc_left_of(lo) : 0.0;  // ∫ h over |x| < c
  const double width = lo < hi ? hi - lo : 0.0;
  if (b >= 0.0) return middle - b * width;
  return 2.0 * (0.5 * kPi - half_disc_left_of(a)) - (middle + b * width);
}

double disc_rectangle_area(double cx, double cy, double radius, double x0, double x1, double y0, double y1) {
  if (!(radius > 0.0) || !(x1 > x0) || !(y1 > y0)) return 0.0;
  const double u0 = (x0 - cx) / radius, u1 = (x1 - cx) / radius, v0 = (y0 - cy) / radius, v1 = (y1 - cy) / radius;
  const double unit = unit_disc_corner_region(u0, v0) - unit_disc_corner_region(u1, v0) - unit_disc_corner_region(u0, v1) +
                      unit_disc_corner_region(u1, v1);
  return std::max(0.0, unit) * radius * radius;
}

}  // namespace gh::analysis
