// Temporal coherence against a position-shuffled null (vortices/coherence.hpp).
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "vortices/coherence.hpp"

using namespace gh::vortices;

namespace {

GridMap valid_map(Eigen::Index n, double h) {
  GridMap m;
  m.grid = {0, 0, h, n, n};
  m.values = Eigen::MatrixXd::Zero(n, n);
  return m;
}

Extremum at(double x, double y, Handedness kind) {
  Extremum e;
  e.x = x;
  e.y = y;
  e.kind = kind;
  return e;
}

// A row of another window's extrema.csv at depth z.
gh::io::ExtremumRow row(double z, double x, double y, Handedness kind) { return {z, x, y, 0, kind, 0}; }

}  // namespace

TEST(Coherence, SameVorticesAreMatchedAndBeatTheShuffledNull) {
  const GridMap map = valid_map(100, 0.001);  // 0.1 m square
  SectionExtrema a{0.02, {}};
  std::vector<gh::io::ExtremumRow> same, moved, flipped;
  for (int k = 0; k < 6; ++k) {
    const Handedness kind = k % 2 ? Handedness::left : Handedness::right;
    a.extrema.push_back(at(0.01 + 0.015 * k, 0.05, kind));
    same.push_back(row(0.02, 0.0105 + 0.015 * k, 0.0505, kind));  // 0.7 mm away
    moved.push_back(row(0.02, 0.01 + 0.015 * k, 0.09, kind));    // 40 mm away
    flipped.push_back(row(0.02, 0.01 + 0.015 * k, 0.05, kind == Handedness::left ? Handedness::right : Handedness::left));
  }
  const Coherence c = coherence({map}, {a}, same, 0.002, 999, 3);
  EXPECT_EQ(c.vortices, 6);
  EXPECT_EQ(c.matched, 6);
  // Chance that a random point lies within 2 mm of a given one: π·2²/100² ≈ 1.3e-3 per pair.
  EXPECT_LT(c.null_mean, 0.2);
  EXPECT_DOUBLE_EQ(c.p_value, 1.0 / 1000.0);
  const Coherence far = coherence({map}, {a}, moved, 0.002, 999, 3);
  EXPECT_EQ(far.matched, 0);
  EXPECT_DOUBLE_EQ(far.p_value, 1.0);
  EXPECT_EQ(coherence({map}, {a}, flipped, 0.002, 99, 3).matched, 0);  // kind must agree
  // Another section's records are not compared.
  std::vector<gh::io::ExtremumRow> elsewhere = same;
  for (auto& r : elsewhere) r.section_z = 0.03;
  EXPECT_EQ(coherence({map}, {a}, elsewhere, 0.002, 9, 3).matched, 0);
  EXPECT_THROW(coherence({map}, {a}, same, 0, 9, 3), gh::InputError);
}
