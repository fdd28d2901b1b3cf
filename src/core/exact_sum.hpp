#pragma once
// A sum of doubles whose result does not depend on the order or grouping of its terms: each term
// is cut to a multiple of 2^-79 (toward zero) and added as a 128-bit integer, which is exact and
// associative. Sums over a distributed run's domains or ranks then give the one-engine run's bits
// whatever the split (the DEM's energy tallies: dem/engine.hpp).
//
// Range: a term's magnitude must stay below 2^47 ≈ 1.4·10^14 (larger ones, and NaN or ±∞, make
// the sum NaN; so does a sum that reaches ±2^47). Resolution 2^-79 ≈ 1.65·10^-24: in joules, far
// below one contact's energy in a sand specimen (≈10^-12 J), so the cut changes a tally by at most
// 1.65·10^-24 J per term.
#include <cmath>
#include <cstdint>
#include <limits>

namespace gh {

class ExactSum {
 public:
  __extension__ typedef __int128 Fixed;
  static constexpr int kFractionBits = 79;

  void add(double x) {
    const double units = x * 0x1p79;  // exact (a power of two)
    if (std::fabs(units) < 0x1p63) {  // |x| < 2^-16: one conversion (truncating toward zero)
      sum_ += static_cast<std::int64_t>(units);
      return;
    }
    add_large(x);
  }
  ExactSum& operator+=(const ExactSum& o) {
    sum_ += o.sum_;
    bad_ = bad_ || o.bad_;
    return *this;
  }
  // Larger terms: x·2^16 (exact) split into its integer part and the fraction, each a 64-bit
  // integer; the two conversions truncate toward zero with the same sign, so together they are
  // trunc(x·2^79) as above.
  [[gnu::noinline, gnu::cold]] void add_large(double x) {
    const double y = x * 0x1p16;
    if (!(std::fabs(y) < 0x1p63)) {  // NaN, ±∞ or out of range
      bad_ = true;
      return;
    }
    const auto whole = static_cast<std::int64_t>(y);
    const double fraction = y - static_cast<double>(whole);  // exact: |fraction| < 1
    const auto low = static_cast<std::int64_t>(fraction * 0x1p63);
    sum_ += static_cast<Fixed>(whole) * (static_cast<Fixed>(1) << 63) + low;
  }

  // The sum rounded to the nearest double (NaN if a term was not representable or it overflowed).
  double value() const {
    constexpr Fixed limit = static_cast<Fixed>(1) << (kFractionBits + 47);
    if (bad_ || sum_ >= limit || sum_ <= -limit) return std::numeric_limits<double>::quiet_NaN();
    return std::ldexp(static_cast<double>(sum_), -kFractionBits);
  }
  // The raw fixed-point value (for messages between ranks) and its reconstruction.
  Fixed fixed() const { return sum_; }
  bool bad() const { return bad_; }
  static ExactSum from(Fixed sum, bool bad) {
    ExactSum s;
    s.sum_ = sum;
    s.bad_ = bad;
    return s;
  }

 private:
  Fixed sum_ = 0;
  bool bad_ = false;
};

}  // namespace gh
