// Grading curves by mass, number-vs-mass sampling, reproducibility by seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.hpp"
#include "specimen/grading.hpp"

using gh::specimen::GradingCurve;

namespace {
const double a = 1.25e-3, b = 3.75e-3;  // the paper's curve
}

TEST(Grading, PaperCurveIsLinearInMass) {
  const auto g = GradingCurve::linear(a, b);
  EXPECT_DOUBLE_EQ(g.mass_passing(2.5e-3), 0.5);
  EXPECT_NEAR(g.diameter_at_mass(0.5), 2.5e-3, 1e-15);
  EXPECT_NEAR(g.mass_passing(1.875e-3), 0.25, 1e-12);
  EXPECT_EQ(g.mass_passing(1e-3), 0.0);
  EXPECT_EQ(g.mass_passing(4e-3), 1.0);
}

TEST(Grading, NumberDistributionIsMassOverDiameterCubed) {
  const auto g = GradingCurve::linear(a, b);
  // Hand values: f_n ∝ d⁻³ on [a, b] → G(d) = (a⁻² − d⁻²)/(a⁻² − b⁻²). In mm: a⁻² = 0.64,
  // b⁻² = 0.071111, so the number median is (0.64 − 0.284444)^(−1/2) = 1.677051 mm, far below the
  // mass median 2.5 mm.
  EXPECT_NEAR(g.diameter_at_number(0.5), 1.677051e-3, 1e-9);
  EXPECT_NEAR(g.number_passing(2.5e-3), (0.64 - 0.16) / (0.64 - 0.0711111), 1e-6);
  // Mean grain volume by Simpson integration of (π d³/6)·d⁻³ against d⁻³ (independent of the closed form).
  const int n = 2000;
  double num = 0, den = 0;
  for (int k = 0; k <= n; ++k) {
    const double d = a + (b - a) * k / n;
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    num += w * std::numbers::pi / 6.0;  // v(d)·d⁻³·d³
    den += w / (d * d * d);
  }
  EXPECT_NEAR(g.mean_grain_volume(), num / den, 1e-6 * num / den);
  // A number-linear grading (uniform d) has E[d³] = (b⁴ − a⁴)/(4(b − a)) = 19.53 mm³ against
  // 8.789 mm³ by mass-linear: the same volume holds 2.22 times fewer spheres.
  EXPECT_NEAR(g.mean_grain_volume() * 6.0 / std::numbers::pi, 8.7891e-9, 1e-12);
}

TEST(Grading, SampleFollowsMassCurve) {
  const auto g = GradingCurve::linear(a, b);
  const double target = 20000 * g.mean_grain_volume();
  const auto s = gh::specimen::draw_grading(g, target, 42);
  EXPECT_NEAR(s.diameters.size(), 20000, 5);
  EXPECT_NEAR(s.solid, target, std::numbers::pi / 6 * b * b * b);
  EXPECT_GE(s.diameters.minCoeff(), a);
  EXPECT_LE(s.diameters.maxCoeff(), b);
  EXPECT_LT(gh::specimen::grading_deviation(g, s.diameters), 0.005);
  const std::vector<double> sieves = {1.5e-3, 2.0e-3, 2.5e-3, 3.0e-3, 3.5e-3};
  const auto f = gh::specimen::mass_passing(s.diameters, sieves);
  for (std::size_t k = 0; k < sieves.size(); ++k) EXPECT_NEAR(f[k], (sieves[k] - a) / (b - a), 0.005) << sieves[k];
  // By number the median is the number median, not d50.
  std::vector<double> d(s.diameters.data(), s.diameters.data() + s.diameters.size());
  std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
  EXPECT_NEAR(d[d.size() / 2], 1.677e-3, 0.01e-3);
}

// 2D (a layer of spheres): the count follows the area of the central sections. Hand value for the
// paper's curve: E[d²] = ln(b/a) / ((a⁻² − b⁻²)/2) = 1.098612 / 0.284444 mm⁻² = 3.862309 mm², so the
// mean section is π/4 of it, 3.033450 mm²; a sample's total area hits the target within one grain
// and its mass curve is the same as in 3D.
TEST(Grading, PlanarSampleFollowsAreaCountAndMassCurve) {
  const auto g = GradingCurve::linear(a, b);
  EXPECT_NEAR(g.mean_grain_area(), 3.033450e-6, 1e-11);
  // On a two-segment curve: Simpson integration of (π d²/4)·f_n against f_n, f_n = slope/d³.
  const GradingCurve two({{1e-3, 0.0}, {2e-3, 0.7}, {4e-3, 1.0}});
  double num = 0, den = 0;
  const int n = 4000;
  for (int k = 0; k <= n; ++k) {
    const double d = 1e-3 + 3e-3 * k / n;
    const double w = (k == 0 || k == n) ? 1 : (k % 2 ? 4 : 2);
    const double fn = (d <= 2e-3 ? 0.7 / 1e-3 : 0.3 / 2e-3) / (d * d * d);
    num += w * std::numbers::pi / 4.0 * d * d * fn, den += w * fn;
  }
  EXPECT_NEAR(two.mean_grain_area(), num / den, 2e-3 * num / den);  // the kink at 2 mm limits Simpson
  const double target = 20000 * g.mean_grain_area();
  const auto s = gh::specimen::draw_grading(g, target, 42, 2);
  EXPECT_NEAR(s.diameters.size(), 20000, 5);
  EXPECT_NEAR(s.solid, target, std::numbers::pi / 4 * b * b);
  EXPECT_LT(gh::specimen::grading_deviation(g, s.diameters), 0.005);
  EXPECT_THROW(gh::specimen::draw_grading(g, target, 42, 1), gh::InputError);
}

TEST(Grading, DeviationDetectsNumberLinearSample) {
  // Diameters evenly spaced in d (linear by NUMBER) are far from the mass-linear line: at d50
  // their mass passing is ∫_a^{2.5} d³ / ∫_a^b d³ = (2.5⁴ − 1.25⁴)/(3.75⁴ − 1.25⁴) = 0.1875.
  const auto g = GradingCurve::linear(a, b);
  Eigen::VectorXd d(100001);
  for (Eigen::Index k = 0; k < d.size(); ++k) d[k] = a + (b - a) * static_cast<double>(k) / static_cast<double>(d.size() - 1);
  EXPECT_NEAR(gh::specimen::mass_passing(d, {2.5e-3})[0], 0.1875, 1e-3);
  EXPECT_GT(gh::specimen::grading_deviation(g, d), 0.3);
}

TEST(Grading, PiecewiseGapGraded) {
  // Half the mass between 1 and 2 mm, none between 2 and 3 mm, half between 3 and 4 mm.
  const GradingCurve g({{1e-3, 0.0}, {2e-3, 0.5}, {3e-3, 0.5}, {4e-3, 1.0}});
  const auto s = gh::specimen::draw_grading(g, 5000 * g.mean_grain_volume(), 7);
  for (double d : s.diameters) EXPECT_FALSE(d > 2e-3 + 1e-12 && d < 3e-3 - 1e-12) << d;
  EXPECT_NEAR(gh::specimen::mass_passing(s.diameters, {2.5e-3})[0], 0.5, 0.01);
  EXPECT_LT(gh::specimen::grading_deviation(g, s.diameters), 0.01);
}

TEST(Grading, SeedReproducibility) {
  const auto g = GradingCurve::linear(a, b);
  const double target = 3000 * g.mean_grain_volume();
  const auto s1 = gh::specimen::draw_grading(g, target, 5);
  const auto s2 = gh::specimen::draw_grading(g, target, 5);
  const auto s3 = gh::specimen::draw_grading(g, target, 6);
  ASSERT_EQ(s1.diameters.size(), s2.diameters.size());
  EXPECT_TRUE(s1.diameters == s2.diameters);
  EXPECT_FALSE(s1.diameters.size() == s3.diameters.size() && s1.diameters == s3.diameters);
  // Statistically equal: both follow the target line.
  EXPECT_LT(gh::specimen::grading_deviation(g, s1.diameters), 0.01);
  EXPECT_LT(gh::specimen::grading_deviation(g, s3.diameters), 0.01);
}

TEST(Grading, BadCurvesRefused) {
  EXPECT_THROW(GradingCurve::linear(3e-3, 2e-3), gh::InputError);
  EXPECT_THROW(GradingCurve::linear(2e-3, 2e-3), gh::InputError);
  EXPECT_THROW(GradingCurve::linear(-1e-3, 2e-3), gh::InputError);
  EXPECT_THROW(GradingCurve({{1e-3, 0.0}}), gh::InputError);
  EXPECT_THROW(GradingCurve({{1e-3, 0.0}, {2e-3, 0.6}, {1.5e-3, 1.0}}), gh::InputError);  // d not increasing
  EXPECT_THROW(GradingCurve({{1e-3, 0.0}, {2e-3, 0.6}, {3e-3, 0.4}, {4e-3, 1.0}}), gh::InputError);  // F decreasing
  EXPECT_THROW(GradingCurve({{1e-3, 0.1}, {2e-3, 1.0}}), gh::InputError);  // does not start at 0
  EXPECT_THROW(GradingCurve({{1e-3, 0.0}, {2e-3, 0.9}}), gh::InputError);  // does not end at 1
  EXPECT_THROW(GradingCurve({{1e-3, 0.0}, {2e-3, 1.5}}), gh::InputError);
}
