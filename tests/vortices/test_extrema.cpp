// Persistence of grid extrema: a hand-computed merge tree, agreement with a brute-force
// neighbourhood test, the stability bound under noise, and masking.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.hpp"
#include "vortices/extrema.hpp"

using namespace gh::vortices;

namespace {

GridMap make_map(Eigen::Index nx, Eigen::Index ny, double spacing = 1.0) {
  GridMap m;
  m.grid.nx = nx;
  m.grid.ny = ny;
  m.grid.spacing = spacing;
  m.values.setZero(nx, ny);
  return m;
}

// Strict 8-neighbourhood extrema of interior points, counted without any union–find.
int brute_force_extrema(const GridMap& m, Handedness kind) {
  int count = 0;
  for (Eigen::Index j = 1; j + 1 < m.grid.ny; ++j)
    for (Eigen::Index i = 1; i + 1 < m.grid.nx; ++i) {
      bool strict = true;
      for (int dj = -1; dj <= 1; ++dj)
        for (int di = -1; di <= 1; ++di) {
          if (di == 0 && dj == 0) continue;
          const double d = m.values(i + di, j + dj) - m.values(i, j);
          if (kind == Handedness::right ? !(d > 0) : !(d < 0)) strict = false;
        }
      count += strict;
    }
  return count;
}

int count_kind(const std::vector<Extremum>& e, Handedness kind) {
  return static_cast<int>(std::count_if(e.begin(), e.end(), [&](const Extremum& x) { return x.kind == kind; }));
}

}  // namespace

// f(i, j) = g(i) + 10 (j − 2)² on a 9 × 5 grid: the minima sit at j = 2 and i = 1, 3, 5, 7 with
// g = 1, 2, 0, 3; the lowest point of the column between two basins is its saddle, and the lowest
// border point is g(0) = g(8) = 9 at j = 2. Merge tree by hand:
//   basin 3 (2) joins basin 1 (1) at g(2) = 5      → persistence 3
//   basin 7 (3) joins basin 5 (0) at g(6) = 7      → persistence 4
//   basin 1 (1) joins basin 5 (0) at g(4) = 6      → persistence 5
//   basin 5 (0) reaches the border at g(0) = 9     → persistence 9.
// There is no interior maximum (along j every column rises towards both borders).
TEST(Extrema, PersistenceOfAHandBuiltMergeTree) {
  const double g[9] = {9, 1, 5, 2, 6, 0, 7, 3, 9};
  GridMap m = make_map(9, 5, 0.5);
  m.grid.x0 = 10;
  m.grid.y0 = -1;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 9; ++i) m.values(i, j) = g[i] + 10.0 * (j - 2) * (j - 2);

  const std::vector<Extremum> all = persistent_extrema(m, 0.0);
  ASSERT_EQ(all.size(), 4u);
  const double expected_i[4] = {5, 1, 7, 3}, expected_p[4] = {9, 5, 4, 3};  // decreasing persistence
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(all[static_cast<std::size_t>(k)].kind, Handedness::right);
    EXPECT_EQ(all[static_cast<std::size_t>(k)].i, expected_i[k]);
    EXPECT_EQ(all[static_cast<std::size_t>(k)].j, 2);
    EXPECT_NEAR(all[static_cast<std::size_t>(k)].persistence, expected_p[k], 1e-12);
  }
  EXPECT_DOUBLE_EQ(all[0].x, 10 + 0.5 * 5);
  EXPECT_DOUBLE_EQ(all[0].y, -1 + 0.5 * 2);
  EXPECT_DOUBLE_EQ(all[0].value, 0.0);

  // The range is 49 (0 to 9 + 40); 7 % of it (3.43) keeps persistence 9, 5 and 4 and drops 3.
  const std::vector<Extremum> kept = persistent_extrema(m, 0.07);
  ASSERT_EQ(kept.size(), 3u);
  for (const auto& e : kept) EXPECT_NE(e.i, 3);

  // The same field upside down: the minima become maxima (left-handed) with the same persistence.
  m.values = -m.values;
  const std::vector<Extremum> flipped = persistent_extrema(m, 0.0);
  ASSERT_EQ(flipped.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(flipped[static_cast<std::size_t>(k)].kind, Handedness::left);
    EXPECT_NEAR(flipped[static_cast<std::size_t>(k)].persistence, expected_p[k], 1e-12);
  }
}

TEST(Extrema, ZeroThresholdFindsExactlyTheStrictNeighbourhoodExtrema) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 5; ++trial) {
    GridMap m = make_map(40 + trial, 30);
    for (Eigen::Index p = 0; p < m.values.size(); ++p) m.values(p) = u(rng);
    const std::vector<Extremum> all = persistent_extrema(m, 0.0);
    EXPECT_EQ(count_kind(all, Handedness::right), brute_force_extrema(m, Handedness::right));
    EXPECT_EQ(count_kind(all, Handedness::left), brute_force_extrema(m, Handedness::left));
    EXPECT_GT(all.size(), 50u);  // white noise: many extrema
  }
}

// Stability of persistence: adding noise of amplitude ε moves every persistence by at most 2ε and
// creates only pairs of persistence ≤ 2ε. One smooth bump of height 1 plus ε = 0.05 noise gives one
// maximum of persistence ≥ 1 − 2ε and nothing else above 2ε.
TEST(Extrema, NoiseExtremaStayBelowTwiceTheNoiseAmplitude) {
  std::mt19937 rng(3);
  const double eps = 0.05;
  std::uniform_real_distribution<double> u(-eps, eps);
  GridMap m = make_map(61, 61, 1.0 / 60);
  for (Eigen::Index j = 0; j < 61; ++j)
    for (Eigen::Index i = 0; i < 61; ++i) {
      const double x = m.x(i) - 0.4, y = m.y(j) - 0.55;
      m.values(i, j) = std::exp(-(x * x + y * y) / (2 * 0.1 * 0.1)) + u(rng);
    }
  const std::vector<Extremum> all = persistent_extrema(m, 0.0);
  ASSERT_GT(all.size(), 100u);
  int strong = 0;
  for (const auto& e : all) {
    if (e.persistence > 2 * eps) {
      ++strong;
      EXPECT_EQ(e.kind, Handedness::left);
      // The bump's maximum: its superlevel set reaches the border (where the field is ±ε) at a
      // level ≤ ε, so its persistence is at least 1 − 2ε.
      EXPECT_GE(e.persistence, 1 - 2 * eps);
    }
  }
  EXPECT_EQ(strong, 1);
}

TEST(Extrema, MaskedPointsSplitTheDomainAndBorderExtremaAreNotReported) {
  // Two bowls separated by a masked column, each minimum measured against its own region's border:
  // left bowl 0 at (2, 3), lowest border points (0, 3) and (4, 3) at 4 → persistence 4; right bowl
  // 1 at (8, 3), lowest border points (6, 3) and (10, 3) at 5 → persistence 4.
  GridMap m = make_map(11, 7);
  for (Eigen::Index j = 0; j < 7; ++j)
    for (Eigen::Index i = 0; i < 11; ++i) {
      const double cx = i < 5 ? 2.0 : 8.0;
      m.values(i, j) = (i - cx) * (i - cx) + (j - 3.0) * (j - 3.0) + (i < 5 ? 0.0 : 1.0);
    }
  m.values.row(5).setConstant(std::numeric_limits<double>::quiet_NaN());
  const std::vector<Extremum> e = persistent_extrema(m, 0.05);
  ASSERT_EQ(e.size(), 2u);
  for (const auto& x : e) {
    EXPECT_EQ(x.kind, Handedness::right);
    EXPECT_EQ(x.j, 3);
    EXPECT_TRUE(x.i == 2 || x.i == 8);
    EXPECT_DOUBLE_EQ(x.persistence, 4.0);
  }
  // A minimum on the grid border (i = 0) is not a vortex centre and is not reported.
  GridMap ramp = make_map(6, 6);
  for (Eigen::Index j = 0; j < 6; ++j)
    for (Eigen::Index i = 0; i < 6; ++i) ramp.values(i, j) = static_cast<double>(i) + 0.1 * (j - 2.5) * (j - 2.5);
  EXPECT_TRUE(persistent_extrema(ramp, 0.0).empty());
}

TEST(Extrema, EmptyMapsAndBadThresholds) {
  GridMap m = make_map(4, 4);
  m.values.setConstant(std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(persistent_extrema(m, 0.05).empty());
  EXPECT_THROW(persistent_extrema(m, -0.1), gh::InputError);
  // A constant field has no extremum of positive persistence.
  m.values.setConstant(2.0);
  EXPECT_TRUE(persistent_extrema(m, 0.0).empty());
}

TEST(Extrema, HandednessNames) {
  EXPECT_EQ(handedness_name(Handedness::right), "right");
  EXPECT_EQ(handedness_name(Handedness::left), "left");
  EXPECT_EQ(parse_handedness("right"), Handedness::right);
  EXPECT_EQ(parse_handedness("left"), Handedness::left);
  EXPECT_THROW(parse_handedness("Right"), gh::InputError);
}
