#pragma once
// Test point clouds: jittered grids of the unit square / cube whose boundary nodes lie exactly on
// the faces (jittered only along them), so the convex hull is the box itself.
#include <Eigen/Core>
#include <random>

namespace gh::test {

// n nodes per side (h = 1/(n−1)); each coordinate of interior nodes moves by up to ±jitter·h.
inline Eigen::MatrixXd jittered_box(int dim, int n, double jitter, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-jitter, jitter);
  const double h = 1.0 / (n - 1);
  const Eigen::Index count = dim == 3 ? static_cast<Eigen::Index>(n) * n * n : static_cast<Eigen::Index>(n) * n;
  Eigen::MatrixXd p(dim, count);
  Eigen::Index c = 0;
  for (int k = 0; k < (dim == 3 ? n : 1); ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++c) {
        const int idx[3] = {i, j, k};
        for (int a = 0; a < dim; ++a) {
          const bool on_face = idx[a] == 0 || idx[a] == n - 1;
          p(a, c) = (idx[a] + (on_face ? 0.0 : uni(rng))) * h;
        }
      }
  return p;
}

}  // namespace gh::test
