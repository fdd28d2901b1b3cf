// Precursor: vortex counts in the final zone, band matching across configurations, and the
// "identified from ε1 on" rule, on synthetic data with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/precursor.hpp"

using namespace gh::analysis;
using Eigen::Vector2d;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;

ShearZone band(const Vector2d& centre, double angle, double thickness, double contrast = 50) {
  ShearZone z;
  z.found = true;
  z.angle = angle;
  z.normal = {-std::sin(angle), std::cos(angle)};
  z.offset = z.normal.dot(centre);
  z.centre = centre;
  z.thickness = thickness;
  z.contrast = contrast;
  return z;
}

// Binomial tail by direct summation of C(n,i) p^i (1-p)^(n-i), the coefficients built by products.
double binomial_tail_reference(int n, int k, double p) {
  double sum = 0;
  for (int i = k; i <= n; ++i) {
    double c = 1;
    for (int j = 1; j <= i; ++j) c = c * (n - i + j) / j;
    sum += c * std::pow(p, i) * std::pow(1 - p, n - i);
  }
  return sum;
}

const Rect2d final_section{{0, 0}, {0.04, 0.14}};
const Rect2d early_section{{0, 0}, {0.04, 0.16}};  // the specimen was taller at small strain

}  // namespace

TEST(Precursor, AffineMapKeepsNormalisedPositions) {
  const Rect2d a{{1, 2}, {3, 6}}, b{{0, 0}, {1, 1}};
  EXPECT_TRUE(map_between(a, b, {2, 4}).isApprox(Vector2d(0.5, 0.5)));
  EXPECT_TRUE(map_between(a, b, {1, 6}).isApprox(Vector2d(0.0, 1.0)));
}

TEST(Precursor, VortexShareCountsCentresInTheFinalZone) {
  const ShearZone final_zone = band({0.02, 0.07}, 0.0, 0.02);  // horizontal, |y - 0.07| <= 0.01
  // Early configuration 0.16 tall: y maps to y·0.14/0.16. Inside: y in [0.0686, 0.0914].
  const std::vector<Vector2d> points = {{0.01, 0.080}, {0.03, 0.090}, {0.02, 0.070}, {0.02, 0.085},
                                        {0.01, 0.075}, {0.03, 0.088}, {0.02, 0.0700}, {0.02, 0.100},
                                        {0.02, 0.060}, {0.02, 0.010}};
  const VortexShare s = vortex_share(points, early_section, final_zone, final_section);
  EXPECT_EQ(s.total, 10);
  EXPECT_EQ(s.inside, 7);
  EXPECT_DOUBLE_EQ(s.fraction, 0.7);
  EXPECT_NEAR(s.area_share, 0.02 / 0.14, 1e-15);
  EXPECT_NEAR(s.enrichment, 0.7 * 7.0, 1e-12);
  EXPECT_NEAR(s.p_value, binomial_tail_reference(10, 7, 1.0 / 7.0), 1e-12);
  EXPECT_LT(s.p_value, 1e-3);
}

TEST(Precursor, InclinedZoneShareIsWidthTimesThicknessOverCosine) {
  const double theta = 60 * kDeg, t = 0.01;
  const ShearZone final_zone = band({0.02, 0.07}, theta, t);
  const VortexShare s = vortex_share({}, final_section, final_zone, final_section);
  EXPECT_NEAR(s.area_share, 0.04 * t / std::cos(theta) / (0.04 * 0.14), 1e-12);
  EXPECT_EQ(s.total, 0);
  EXPECT_EQ(s.p_value, 1.0);
}

TEST(Precursor, BinomialTailMatchesDirectSummation) {
  for (int n : {1, 5, 20, 60})
    for (int k = 0; k <= n; k += std::max(1, n / 7))
      for (double p : {0.05, 0.2, 0.5}) EXPECT_NEAR(binomial_upper_tail(n, k, p), binomial_tail_reference(n, k, p), 1e-12);
  EXPECT_EQ(binomial_upper_tail(5, 6, 0.3), 0.0);
}

TEST(Precursor, BandComparisonAcrossConfigurations) {
  const double t = 0.02;
  const ShearZone final_zone = band({0.02, 0.07}, 60 * kDeg, t);
  const MatchCriteria criteria;  // 10°, contrast 2
  // The same band in the taller early section: the centre scales with the height and the slope with
  // the aspect ratio, tan θ_early = tan θ_final · (0.16 / 0.14).
  const double early_angle = std::atan(std::tan(60 * kDeg) * 0.16 / 0.14);
  const auto same = compare_to_final(band({0.02, 0.08}, early_angle, t), early_section, final_zone, final_section, criteria);
  EXPECT_TRUE(same.matches);
  EXPECT_NEAR(same.angle_difference, 0.0, 1e-9);
  EXPECT_NEAR(same.offset, 0.0, 1e-12);
  // Rotated by 15° about the same centre: fails on the angle.
  const auto turned = compare_to_final(band({0.02, 0.07}, 75 * kDeg, t), final_section, final_zone, final_section, criteria);
  EXPECT_FALSE(turned.matches);
  EXPECT_NEAR(turned.angle_difference, 15 * kDeg, 1e-9);
  // Shifted along y by Δ: perpendicular offset Δ·cos θ; 0.6·t is more than t/2 away.
  const double dy = 0.6 * t / std::cos(60 * kDeg);
  const auto shifted = compare_to_final(band({0.02, 0.07 + dy}, 60 * kDeg, t), final_section, final_zone, final_section, criteria);
  EXPECT_FALSE(shifted.matches);
  EXPECT_NEAR(shifted.offset, 0.6 * t, 1e-12);
  const auto near = compare_to_final(band({0.02, 0.07 + dy / 2}, 62 * kDeg, t), final_section, final_zone, final_section, criteria);
  EXPECT_TRUE(near.matches);
  // A faint detection does not count, nor does a missing one.
  EXPECT_FALSE(compare_to_final(band({0.02, 0.07}, 60 * kDeg, t, 1.5), final_section, final_zone, final_section, criteria).matches);
  EXPECT_FALSE(compare_to_final(ShearZone{}, final_section, final_zone, final_section, criteria).matches);
}

TEST(Precursor, EarliestPersistentIdentification) {
  using V = std::vector<std::optional<bool>>;
  EXPECT_EQ(earliest_persistent(V{false, true, false, true, true, true}), 3u);
  EXPECT_EQ(earliest_persistent(V{true, true, true}), 0u);
  EXPECT_FALSE(earliest_persistent(V{true, true, false}).has_value());
  EXPECT_FALSE(earliest_persistent(V{}).has_value());
  // Snapshots without data do not interrupt a run.
  EXPECT_EQ(earliest_persistent(V{false, true, std::nullopt, true, std::nullopt}), 1u);
}

TEST(Precursor, PointDensityIntegratesToTheCount) {
  const Grid2D g{-0.02, -0.02, 0.5e-3, 0.5e-3, 81, 81};
  const std::vector<Vector2d> points = {{0, 0}, {0, 0}, {0.004, -0.003}};  // two vortices at the origin
  const auto density = point_density(g, points, 2e-3);
  EXPECT_NEAR(density.sum() * g.dx * g.dy, 3.0, 1e-6);
  Eigen::Index i, j;
  density.maxCoeff(&i, &j);
  EXPECT_NEAR(g.x(static_cast<int>(i)), 0.0, 1e-12);
  EXPECT_NEAR(g.y(static_cast<int>(j)), 0.0, 1e-12);
}

TEST(Precursor, EarliestStrainFromDetectedBandsOnSyntheticMaps) {
  // Rotation-like maps at six strains; the band sits in the final place at 2 %, is elsewhere at 3 %,
  // and stays in the final place from 5 % on: the rule must answer 5 %.
  const Grid2D g{6.25e-3, 6.25e-3, 2.5e-3, 2.5e-3, 12, 52};
  const Rect2d section{{0, 0}, {0.04, 0.14}};
  struct Stage {
    double eps1;
    Vector2d centre;
    double angle_deg;
  };
  const std::vector<Stage> stages = {{0.01, {0.02, 0.07}, -60}, {0.02, {0.02, 0.07}, 60}, {0.03, {0.02, 0.10}, 60},
                                     {0.05, {0.02, 0.072}, 58}, {0.10, {0.02, 0.07}, 61}, {0.20, {0.02, 0.07}, 60}};
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0, 0.02);
  std::vector<ShearZone> zones;
  for (const auto& st : stages) {
    const Vector2d n(-std::sin(st.angle_deg * kDeg), std::cos(st.angle_deg * kDeg));
    Eigen::ArrayXXd map(g.nx, g.ny);
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.ny; ++j)
        map(i, j) = (std::abs(n.dot(Vector2d(g.x(i), g.y(j)) - st.centre)) <= 0.0125 ? 0.5 : 0.1) + noise(rng);
    zones.push_back(detect_shear_zone(g, map));
  }
  std::vector<std::optional<bool>> identified;
  for (const auto& z : zones) identified.push_back(compare_to_final(z, section, zones.back(), section, {}).matches);
  const std::vector<std::optional<bool>> expected = {false, true, false, true, true, true};
  EXPECT_EQ(identified, expected);
  const auto k = earliest_persistent(identified);
  ASSERT_TRUE(k.has_value());
  EXPECT_DOUBLE_EQ(stages[*k].eps1, 0.05);
}

TEST(Precursor, SmoothNoiseMapsDoNotMatchTheFinalBand) {
  // Maps of spatially correlated noise (white noise averaged over 5 × 5 cells, like cell averaging)
  // have no band; the detector still returns its best strip, whose direction and position alone
  // agree with a fixed final band in a few per cent of cases, but the contrast criterion rejects them
  // (measured: 0 of 400 seeds with the default criteria, 10 of 400 on geometry alone).
  const Grid2D g{6.25e-3, 6.25e-3, 2.5e-3, 2.5e-3, 12, 52};
  const Rect2d section{{0, 0}, {0.04, 0.14}};
  const ShearZone final_zone = band({0.02, 0.07}, 60 * kDeg, 0.025);
  int matches = 0, geometric = 0;
  const int maps = 60;
  for (int seed = 0; seed < maps; ++seed) {
    std::mt19937 rng(1000 + seed);
    std::normal_distribution<double> n;
    Eigen::ArrayXXd white(g.nx + 4, g.ny + 4);
    for (Eigen::Index k = 0; k < white.size(); ++k) white.data()[k] = n(rng);
    Eigen::ArrayXXd map(g.nx, g.ny);
    for (int i = 0; i < g.nx; ++i)
      for (int j = 0; j < g.ny; ++j) map(i, j) = 0.5 + 0.05 * white.block(i, j, 5, 5).mean();
    const ShearZone z = detect_shear_zone(g, map);
    matches += compare_to_final(z, section, final_zone, section, {}).matches;
    MatchCriteria geometry_only;
    geometry_only.min_contrast = 0;
    geometric += compare_to_final(z, section, final_zone, section, geometry_only).matches;
  }
  EXPECT_EQ(matches, 0);
  EXPECT_GE(geometric, 1) << "these seeds must include chance alignments, or the test proves nothing";
  EXPECT_LE(geometric, maps / 5);  // the geometric test alone is not enough, hence the contrast criterion
}
