// ordered_sum adds its terms one at a time in index order: the same bits in every build, which
// Eigen's packet-wise reductions do not give (core/ordered_sum.hpp).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <cmath>

#include "core/ordered_sum.hpp"

namespace {

// 2^53 + 1 rounds back to 2^53 (ties to even), so in index order every 1 after the big term is
// lost: ((2^53 + 1) + 1) + 1 … − 2^53 = 0. Any regrouping that adds some of the ones together
// first (pairs, packets of 2, 4 or 8) keeps them: 2 + 2 = 4 is representable next to 2^53.
TEST(OrderedSum, AddsInIndexOrder) {
  Eigen::VectorXd v(10);
  v << 0x1p53, 1, 1, 1, 1, 1, 1, 1, 1, -0x1p53;
  EXPECT_EQ(gh::ordered_sum(v.size(), [&](Eigen::Index i) { return v[i]; }), 0.0);
  // Reversed, −2^53 comes first and every partial sum −2^53 + k (k ≤ 8) is exact: 8.
  EXPECT_EQ(gh::ordered_sum(v.size(), [&](Eigen::Index i) { return v[v.size() - 1 - i]; }), 8.0);
}

TEST(OrderedSum, DotAndNormOverEveryCoefficient) {
  Eigen::MatrixXd a(2, 3), b(2, 3);
  a << 1, 2, 3, 4, 5, 6;
  b << 6, 5, 4, 3, 2, 1;
  EXPECT_EQ(gh::ordered_dot(a, b), 1 * 6 + 2 * 5 + 3 * 4 + 4 * 3 + 5 * 2 + 6 * 1);
  EXPECT_EQ(gh::ordered_norm(a - b), std::sqrt(25.0 + 9 + 1 + 1 + 9 + 25));
  EXPECT_EQ(gh::ordered_norm(Eigen::VectorXd()), 0.0);
}

}  // namespace
