// Shear zone detection on synthetic bands of known position, inclination and thickness.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/shear_zone.hpp"

using namespace gh::analysis;
using Eigen::Vector2d;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

// The paper's mid-section grid: 40 × 140 mm, cells of 12.5 mm moved by 2.5 mm.
Grid2D paper_grid() { return {6.25e-3, 6.25e-3, 2.5e-3, 2.5e-3, 12, 52}; }

struct Band {
  Vector2d point;    // on the centre line
  double angle;      // rad, to +x
  double distance(const Vector2d& p) const { return Vector2d(-std::sin(angle), std::cos(angle)).dot(p - point); }
};

template <class Profile>
Eigen::ArrayXXd make_map(const Grid2D& g, const Band& band, Profile profile, double noise, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::ArrayXXd v(g.nx, g.ny);
  for (int i = 0; i < g.nx; ++i)
    for (int j = 0; j < g.ny; ++j) v(i, j) = profile(band.distance({g.x(i), g.y(j)})) + noise * n(rng);
  return v;
}

double acute_angle_between(double a, double b) {
  double d = std::fmod(std::abs(a - b), kPi);
  return std::min(d, kPi - d);
}

void expect_zone(const ShearZone& z, const Band& band, double thickness, double thickness_tol) {
  ASSERT_TRUE(z.found);
  EXPECT_LT(acute_angle_between(z.angle, band.angle), 1.0 * kDeg) << "angle " << z.angle / kDeg;
  EXPECT_LT(std::abs(band.distance(z.centre)), 1.25e-3) << "centre off the planted line";
  EXPECT_NEAR(z.thickness, thickness, thickness_tol);
  EXPECT_FALSE(z.thickness_truncated);
  EXPECT_GT(z.angle, -0.5 * kPi);
  EXPECT_LE(z.angle, 0.5 * kPi);
}

}  // namespace

TEST(ShearZone, TopHatBandOfKnownInclinationAndThickness) {
  const Grid2D g = paper_grid();
  for (double angle_deg : {60.0, -55.0, 35.0}) {
    const Band band{{20e-3, 70e-3}, angle_deg * kDeg};
    const double t = 25e-3;  // the paper's ~10 d50
    auto top_hat = [&](double d) { return std::abs(d) <= 0.5 * t ? 30.0 * kDeg : 3.0 * kDeg; };
    const auto map = make_map(g, band, top_hat, 1.0 * kDeg, 11);
    const ShearZone z = detect_shear_zone(g, map);
    SCOPED_TRACE(angle_deg);
    // FWHM of a top-hat is its width, up to the binning (half a grid step) and the cell spacing.
    expect_zone(z, band, t, 2.5e-3);
    EXPECT_NEAR(z.background, 3.0 * kDeg, 0.5 * kDeg);
    EXPECT_NEAR(z.peak, 30.0 * kDeg, 1.5 * kDeg);
    EXPECT_GT(z.contrast, 10.0);
    const auto means = zone_means(z, g, map);
    EXPECT_NEAR(means.inside, 30.0 * kDeg, 2.0 * kDeg);
    EXPECT_NEAR(means.outside, 3.0 * kDeg, 1.0 * kDeg);
  }
}

TEST(ShearZone, GaussianBandHasItsFullWidthAtHalfMaximum) {
  const Grid2D g = paper_grid();
  const Band band{{18e-3, 64e-3}, 58.0 * kDeg};
  const double sigma = 8e-3;
  auto gauss = [&](double d) { return 0.55 + 0.2 * std::exp(-d * d / (2 * sigma * sigma)); };  // a void-ratio band
  const ShearZone z = detect_shear_zone(g, make_map(g, band, gauss, 0.005, 5));
  expect_zone(z, band, 2.0 * std::sqrt(2.0 * std::log(2.0)) * sigma, 0.1 * 2.3548 * sigma);
}

TEST(ShearZone, ConstantOrTinyMapsHaveNoBand) {
  const Grid2D g = paper_grid();
  EXPECT_FALSE(detect_shear_zone(g, Eigen::ArrayXXd::Constant(g.nx, g.ny, 0.6)).found);
  const Grid2D tiny{0, 0, 1e-3, 1e-3, 2, 10};
  EXPECT_FALSE(detect_shear_zone(tiny, Eigen::ArrayXXd::Random(2, 10)).found);
}

TEST(ShearZone, UndefinedCellsAreIgnored) {
  const Grid2D g = paper_grid();
  const Band band{{20e-3, 70e-3}, 60 * kDeg};
  auto top_hat = [&](double d) { return std::abs(d) <= 12.5e-3 ? 1.0 : 0.1; };
  Eigen::ArrayXXd map = make_map(g, band, top_hat, 0.02, 2);
  for (int j = 0; j < 6; ++j) map.col(j).setConstant(std::numeric_limits<double>::quiet_NaN());  // bottom rows
  expect_zone(detect_shear_zone(g, map), band, 25e-3, 2.5e-3);
}

TEST(ShearZone, StripAreaInARectangleIsExact) {
  ShearZone z;
  z.found = true;
  const Rect2d r{{0, 0}, {0.04, 0.14}};
  // Horizontal band of thickness t: area W·t.
  z.normal = {0, 1};
  z.offset = 0.07;
  z.thickness = 0.02;
  EXPECT_NEAR(zone_area_in(z, r), 0.04 * 0.02, 1e-15);
  // Band at 60° through the centre, crossing the full width: area W·t / cos θ.
  const double theta = 60 * kDeg;
  z.normal = {-std::sin(theta), std::cos(theta)};
  z.offset = z.normal.dot(Vector2d(0.02, 0.07));
  z.thickness = 0.01;
  EXPECT_NEAR(zone_area_in(z, r), 0.04 * 0.01 / std::cos(theta), 1e-15);
  // A band outside the rectangle has no area; one covering it has all of it.
  z.offset += 1.0;
  EXPECT_NEAR(zone_area_in(z, r), 0.0, 1e-18);
  z.thickness = 10.0;
  EXPECT_NEAR(zone_area_in(z, r), r.area(), 1e-15);
}
