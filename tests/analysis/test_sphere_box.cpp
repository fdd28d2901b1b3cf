// Exact sphere–box intersection volume against independent values: closed-form special cases,
// additivity, and a fine quadrature of the exact chord length for random boxes.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/sphere_box.hpp"

using gh::Box;
using gh::Vec3;
using gh::analysis::sphere_box_volume;
using gh::analysis::disc_rectangle_area;

namespace {

constexpr double kPi = std::numbers::pi;

Box make_box(Vec3 lo, Vec3 hi) {
  Box b;
  b.lo = lo;
  b.hi = hi;
  return b;
}

double ball(double r) { return 4.0 / 3.0 * kPi * r * r * r; }

// Spherical cap of height h (textbook formula).
double cap(double r, double h) { return kPi * h * h * (3 * r - h) / 3; }

// Independent reference: ∫∫ over x, y of the exact z-chord of the ball clipped to [z0, z1], by a
// composite Gauss–Legendre rule on many sub-squares. The integrand is continuous; its square-root edges
// limit the accuracy to about 1e-6 of the ball's volume at this resolution.
double quadrature_volume(const Vec3& c, double r, const Box& b) {
  static const double node[4] = {-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526};
  static const double weight[4] = {0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538};
  const double x0 = std::max(b.lo.x(), c.x() - r), x1 = std::min(b.hi.x(), c.x() + r);
  const double y0 = std::max(b.lo.y(), c.y() - r), y1 = std::min(b.hi.y(), c.y() + r);
  if (x1 <= x0 || y1 <= y0) return 0.0;
  const int n = 400;
  const double hx = (x1 - x0) / n, hy = (y1 - y0) / n;
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int a = 0; a < 4; ++a) {
      const double x = x0 + (i + 0.5 * (1 + node[a])) * hx;
      for (int j = 0; j < n; ++j)
        for (int q = 0; q < 4; ++q) {
          const double y = y0 + (j + 0.5 * (1 + node[q])) * hy;
          const double rho2 = (x - c.x()) * (x - c.x()) + (y - c.y()) * (y - c.y());
          if (rho2 >= r * r) continue;
          const double h = std::sqrt(r * r - rho2);
          const double len = std::min(b.hi.z(), c.z() + h) - std::max(b.lo.z(), c.z() - h);
          if (len > 0) sum += weight[a] * weight[q] * len;
        }
    }
  return sum * 0.25 * hx * hy;
}

}  // namespace

TEST(SphereBox, SphereInsideGivesTheBallVolume) {
  const Vec3 c(0.3, -0.2, 1.1);
  EXPECT_NEAR(sphere_box_volume(c, 0.5, make_box(Vec3(-1, -1, 0), Vec3(1, 1, 2))), ball(0.5), 1e-15);
  // Touching faces from inside still is the whole ball.
  EXPECT_NEAR(sphere_box_volume(c, 0.5, make_box(c.array() - 0.5, c.array() + 0.5)), ball(0.5), 1e-14);
}

TEST(SphereBox, DisjointOrDegenerateGivesZero) {
  EXPECT_EQ(sphere_box_volume(Vec3(0, 0, 0), 1.0, make_box(Vec3(1.0, -5, -5), Vec3(2, 5, 5))), 0.0);
  EXPECT_EQ(sphere_box_volume(Vec3(0, 0, 0), 1.0, make_box(Vec3(0.8, 0.8, -5), Vec3(2, 2, 5))), 0.0);  // corner gap
  EXPECT_EQ(sphere_box_volume(Vec3(0, 0, 0), 0.0, make_box(Vec3(-1, -1, -1), Vec3(1, 1, 1))), 0.0);
  EXPECT_EQ(sphere_box_volume(Vec3(0, 0, 0), 1.0, make_box(Vec3(0, 0, 0), Vec3(0, 1, 1))), 0.0);
}

TEST(SphereBox, HalfSpaceCutsAreSphericalCaps) {
  const double r = 2.0;
  for (double h : {0.0, 0.01, 0.5, 1.0, 2.0, 3.3, 3.999, 4.0}) {
    // Box above the plane z = r - h of a sphere at the origin: a cap of height h, along each axis.
    for (int axis = 0; axis < 3; ++axis) {
      Vec3 lo = Vec3::Constant(-10), hi = Vec3::Constant(10);
      lo(axis) = r - h;
      EXPECT_NEAR(sphere_box_volume(Vec3::Zero(), r, make_box(lo, hi)), cap(r, h), 1e-12) << "h " << h;
      // And the same cap cut from below.
      Vec3 lo2 = Vec3::Constant(-10), hi2 = Vec3::Constant(10);
      hi2(axis) = -(r - h);
      EXPECT_NEAR(sphere_box_volume(Vec3::Zero(), r, make_box(lo2, hi2)), cap(r, h), 1e-12) << "h " << h;
    }
  }
}

TEST(SphereBox, OctantsQuadrantsAndSlabsThroughTheCentre) {
  const Vec3 c(1, 2, 3);
  const double r = 0.7;
  EXPECT_NEAR(sphere_box_volume(c, r, make_box(c, c.array() + 5)), ball(r) / 8, 1e-14);
  EXPECT_NEAR(sphere_box_volume(c, r, make_box(c.array() - 5, c)), ball(r) / 8, 1e-14);
  EXPECT_NEAR(sphere_box_volume(c, r, make_box(Vec3(c.x(), c.y(), -9), Vec3(9, 9, 9))), ball(r) / 4, 1e-14);
  // Slab |z - cz| <= a: ball minus two caps of height r - a.
  const double a = 0.25;
  EXPECT_NEAR(sphere_box_volume(c, r, make_box(Vec3(-9, -9, c.z() - a), Vec3(9, 9, c.z() + a))),
              ball(r) - 2 * cap(r, r - a), 1e-14);
}

TEST(SphereBox, EightOctantBoxesAroundAnOffCentrePointSumToTheBall) {
  // Splitting space at an arbitrary point p into 8 boxes: the pieces are computed by different
  // corner terms and reductions, yet must add up to the ball exactly.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int trial = 0; trial < 50; ++trial) {
    const Vec3 p(u(rng), u(rng), u(rng));
    double sum = 0;
    for (int m = 0; m < 8; ++m) {
      Vec3 lo, hi;
      for (int k = 0; k < 3; ++k) {
        lo(k) = (m >> k) & 1 ? p(k) : -5.0;
        hi(k) = (m >> k) & 1 ? 5.0 : p(k);
      }
      sum += sphere_box_volume(Vec3::Zero(), 1.0, make_box(lo, hi));
    }
    EXPECT_NEAR(sum, ball(1.0), 1e-12) << p.transpose();
  }
}

TEST(SphereBox, RandomBoxesSplitByAPlaneAreAdditive) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> corner(-1.4, 1.0), size(0.01, 2.0), unit(0.0, 1.0);
  for (int trial = 0; trial < 500; ++trial) {
    const Vec3 lo(corner(rng), corner(rng), corner(rng));
    const Vec3 hi = lo + Vec3(size(rng), size(rng), size(rng));
    const int axis = trial % 3;
    const double cut = lo(axis) + unit(rng) * (hi(axis) - lo(axis));
    Vec3 mid_hi = hi, mid_lo = lo;
    mid_hi(axis) = cut;
    mid_lo(axis) = cut;
    const double whole = sphere_box_volume(Vec3::Zero(), 1.0, make_box(lo, hi));
    const double parts = sphere_box_volume(Vec3::Zero(), 1.0, make_box(lo, mid_hi)) +
                         sphere_box_volume(Vec3::Zero(), 1.0, make_box(mid_lo, hi));
    EXPECT_NEAR(whole, parts, 1e-12) << lo.transpose() << " / " << hi.transpose() << " cut " << cut;
    EXPECT_GE(whole, 0.0);
    EXPECT_LE(whole, std::min(ball(1.0), make_box(lo, hi).volume()) + 1e-12);
  }
}

TEST(SphereBox, RandomBoxesMatchQuadratureOfTheExactChord) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> corner(-1.3, 0.9), size(0.05, 1.6);
  const Vec3 c(0.0, 0.0, 0.0);
  const double r = 1.0;
  for (int trial = 0; trial < 12; ++trial) {
    Vec3 lo(corner(rng), corner(rng), corner(rng));
    Vec3 hi = lo + Vec3(size(rng), size(rng), size(rng));
    const Box b = make_box(lo, hi);
    EXPECT_NEAR(sphere_box_volume(c, r, b), quadrature_volume(c, r, b), 2e-6 * ball(r))
        << lo.transpose() << " / " << hi.transpose();
  }
}

TEST(SphereBox, ScalesAsRadiusCubedAndIsTranslationInvariant) {
  const Box unit = make_box(Vec3(-0.3, 0.1, -2), Vec3(0.4, 0.9, 0.2));
  const double v1 = sphere_box_volume(Vec3::Zero(), 1.0, unit);
  const double s = 1.25e-3;  // a sand grain
  const Vec3 shift(0.02, 0.07, 0.04);
  const Box scaled = make_box(unit.lo * s + shift, unit.hi * s + shift);
  EXPECT_NEAR(sphere_box_volume(shift, s, scaled), v1 * s * s * s, 1e-12 * s * s * s);
  EXPECT_GT(v1, 0.0);
}

// 2D: the disc's area cut by rectangles, against the disc's own geometry (whole, half, quarter,
// a circular segment) and a quadrature of the exact chord length on random rectangles.
TEST(DiscRectangle, WholeHalfQuarterSegmentAndQuadrature) {
  const double r = 1.25e-3, pi = std::numbers::pi;
  EXPECT_NEAR(disc_rectangle_area(0.3, -0.2, r, -1, 1, -1, 1), pi * r * r, 1e-15);
  EXPECT_NEAR(disc_rectangle_area(0.3, -0.2, r, 0.3, 1, -1, 1), 0.5 * pi * r * r, 1e-15);
  EXPECT_NEAR(disc_rectangle_area(0.3, -0.2, r, -1, 0.3, -0.2, 1), 0.25 * pi * r * r, 1e-15);
  EXPECT_EQ(disc_rectangle_area(0.3, -0.2, r, 0.3 + r, 1, -1, 1), 0.0);
  EXPECT_EQ(disc_rectangle_area(0.3, -0.2, 0.0, -1, 1, -1, 1), 0.0);
  // The segment beyond x = h·r: r²·(acos(h) − h·sqrt(1 − h²)).
  for (double h : {-0.7, -0.1, 0.0, 0.35, 0.9}) {
    EXPECT_NEAR(disc_rectangle_area(0, 0, 1, h, 5, -5, 5), std::acos(h) - h * std::sqrt(1 - h * h), 1e-14) << h;
    EXPECT_NEAR(disc_rectangle_area(0, 0, 1, -5, 5, h, 5), std::acos(h) - h * std::sqrt(1 - h * h), 1e-14) << h;
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> corner(-1.3, 0.9), size(0.05, 1.6);
  for (int trial = 0; trial < 20; ++trial) {
    const double x0 = corner(rng), y0 = corner(rng), x1 = x0 + size(rng), y1 = y0 + size(rng);
    // Midpoint rule over x of the exact chord length inside [y0, y1].
    const int n = 200000;
    double q = 0;
    for (int k = 0; k < n; ++k) {
      const double x = std::max(x0, -1.0) + (std::min(x1, 1.0) - std::max(x0, -1.0)) * (k + 0.5) / n;
      const double h = std::sqrt(std::max(0.0, 1 - x * x));
      q += std::max(0.0, std::min(h, y1) - std::max(-h, y0));
    }
    q *= std::max(0.0, std::min(x1, 1.0) - std::max(x0, -1.0)) / n;
    EXPECT_NEAR(disc_rectangle_area(0, 0, 1, x0, x1, y0, y1), q, 1e-8) << x0 << " " << x1 << " " << y0 << " " << y1;
    // Four rectangles around an inner point tile the disc.
    const double px = 0.5 * (x0 + x1) * 0.5, py = 0.5 * (y0 + y1) * 0.5;
    const double sum = disc_rectangle_area(0, 0, 1, -2, px, -2, py) + disc_rectangle_area(0, 0, 1, px, 2, -2, py) +
                       disc_rectangle_area(0, 0, 1, -2, px, py, 2) + disc_rectangle_area(0, 0, 1, px, 2, py, 2);
    EXPECT_NEAR(sum, pi, 1e-13);
  }
}
