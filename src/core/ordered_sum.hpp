#pragma once
// Σ f(i) for i = 0 … n−1, added one at a time in index order. Eigen's reductions over long vectors
// (`.sum()`, `.norm()`, `.dot()`) add in packets of the build's SIMD width (2 doubles with the
// portable SSE2 build, 8 with `-DGH_NATIVE=ON` on AVX-512), so their last bits depend on the build;
// a sum in one fixed order does not (GCC keeps a loop's floating-point order without -ffast-math,
// and every build compiles with -ffp-contract=off: CMakeLists.txt). For sums that reach outputs or
// decisions of a run (void ratio, kinetic energy, the unbalanced force ratio, a specimen's weight,
// the HHD's residuals).
#include <Eigen/Core>
#include <cmath>

namespace gh {

template <class Term>
double ordered_sum(Eigen::Index n, Term&& term) {
  double sum = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) sum += term(i);
  return sum;
}

// a·b and |a| over every coefficient of equal-sized dense arrays or expressions, in storage order
// (for vectors as long as a mesh's nodes: the HHD's residuals and its curl–curl PCG).
template <class A, class B>
double ordered_dot(const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b) {
  return ordered_sum(a.size(), [&](Eigen::Index i) { return a.coeff(i) * b.coeff(i); });
}
template <class A>
double ordered_norm(const Eigen::DenseBase<A>& a) {
  return std::sqrt(ordered_dot(a, a));
}

}  // namespace gh
