// ExactSum (core/exact_sum.hpp): the sum of a set of doubles, whatever their order and grouping,
// against sums known exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/exact_sum.hpp"

using gh::ExactSum;

namespace {

ExactSum sum_of(const std::vector<double>& x) {
  ExactSum s;
  for (double v : x) s.add(v);
  return s;
}

}  // namespace

// Terms on the 2^-40 grid, of mixed signs and magnitudes 1e-12 to 1e3: their sum is exact in
// integers of 2^-40, computed here independently with a 64-bit integer.
TEST(ExactSum, MatchesAnIntegerSumOfGridTerms) {
  std::mt19937_64 rng(3);
  std::uniform_int_distribution<std::int64_t> mant(-(std::int64_t{1} << 52), std::int64_t{1} << 52);
  std::uniform_int_distribution<int> shift(0, 10);
  std::vector<double> x;
  std::int64_t units = 0;  // of 2^-40
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t m = mant(rng) >> shift(rng);  // |m| ≤ 2^52: exact as a double
    x.push_back(std::ldexp(static_cast<double>(m), -40));
    units += m;
  }
  EXPECT_EQ(sum_of(x).value(), std::ldexp(static_cast<double>(units), -40));
}

// Any order and any grouping into partial sums gives the same bits (naive double sums do not).
TEST(ExactSum, OrderAndGroupingDoNotMatter) {
  std::mt19937_64 rng(5);
  std::lognormal_distribution<double> mag(-30.0, 6.0);  // 1e-25 ... 1e-5, as contact energies
  std::vector<double> x;
  for (int i = 0; i < 20000; ++i) x.push_back((i % 3 == 0 ? -1.0 : 1.0) * mag(rng));
  const double reference = sum_of(x).value();
  double naive_spread = 0.0, naive0 = 0.0;
  for (int trial = 0; trial < 20; ++trial) {
    std::shuffle(x.begin(), x.end(), rng);
    // Split into blocks of a random size, summed apart, then together.
    std::uniform_int_distribution<std::size_t> block(1, 700);
    ExactSum total;
    for (std::size_t k = 0; k < x.size();) {
      const std::size_t end = std::min(x.size(), k + block(rng));
      ExactSum part;
      for (; k < end; ++k) part.add(x[k]);
      total += part;
    }
    EXPECT_EQ(total.value(), reference) << "trial " << trial;
    double naive = 0.0;
    for (double v : x) naive += v;
    if (trial == 0) naive0 = naive;
    naive_spread = std::max(naive_spread, std::abs(naive - naive0));
  }
  EXPECT_GT(naive_spread, 0.0);  // the test's terms do tell orders apart
  EXPECT_NEAR(reference, naive0, 1e-12 * std::abs(reference));
}

// Each term is cut toward zero to a multiple of 2^-79; what is below it is dropped.
TEST(ExactSum, CutsEachTermTowardZeroAt2ToTheMinus79) {
  ExactSum a;
  a.add(std::ldexp(1.0, -80));
  EXPECT_EQ(a.value(), 0.0);
  ExactSum b;
  b.add(-3 * std::ldexp(1.0, -80));  // −1.5 units → −1
  EXPECT_EQ(b.value(), -std::ldexp(1.0, -79));
  ExactSum c;
  c.add(1.0 + std::ldexp(1.0, -52));
  c.add(-1.0);
  EXPECT_EQ(c.value(), std::ldexp(1.0, -52));  // no cancellation error
}

// Not representable terms and sums out of range make the sum NaN instead of a wrong number.
TEST(ExactSum, NaNInfinityAndOutOfRangeGiveNaN) {
  const double inf = std::numeric_limits<double>::infinity();
  for (double bad : {std::nan(""), inf, -inf, std::ldexp(1.0, 47), -std::ldexp(1.0, 48)}) {
    ExactSum s;
    s.add(1.0);
    s.add(bad);
    s.add(1.0);
    EXPECT_TRUE(std::isnan(s.value())) << bad;
    ExactSum t;
    t += s;
    EXPECT_TRUE(std::isnan(t.value()));
  }
  ExactSum big;
  big.add(std::ldexp(1.0, 46));
  EXPECT_EQ(big.value(), std::ldexp(1.0, 46));
  big.add(std::ldexp(1.0, 46));  // the sum reaches 2^47
  EXPECT_TRUE(std::isnan(big.value()));
}

// The fixed-point value and its flag rebuild the sum (messages between MPI ranks).
TEST(ExactSum, RebuiltFromItsFixedPointValue) {
  ExactSum s;
  s.add(-1.25e-3);
  s.add(3.0e-17);
  const ExactSum t = ExactSum::from(s.fixed(), s.bad());
  EXPECT_EQ(t.value(), s.value());
  EXPECT_LT(s.value(), 0.0);
}
