// Virtual nodes: grid layout and the Gaussian average, checked against a direct evaluation of the
// defining formula.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "core/error.hpp"
#include "hhd/padding.hpp"

namespace gh::test {
namespace {

Eigen::MatrixXd cloud(int dim, Eigen::Index n, unsigned seed, double size) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, size);
  Eigen::MatrixXd p(dim, n);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = u(rng);
  return p;
}

TEST(Padding, GridCountsAndPlacement) {
  Eigen::MatrixXd p(2, 4);
  p << 0, 1, 0, 1, 0, 0, 2, 2;  // the box [0,1]×[0,2]
  const Eigen::MatrixXd d = Eigen::MatrixXd::Zero(2, 4);
  hhd::VirtualOptions opt;
  opt.distance = 0.5;
  opt.spacing = 0.25;
  opt.radius = 1.0;
  opt.jitter = 0;  // the exact grid
  const hhd::Padded pad = hhd::pad_with_virtual_nodes(p, d, opt);
  // Grid [−0.5, 1.5] × [−0.5, 2.5] at 0.25: 9 × 13 nodes; left out: those strictly inside the box
  // enlarged by the margin (= spacing), (−0.25, 1.25) × (−0.25, 2.25) → 5 × 9 grid nodes.
  EXPECT_EQ(pad.grid_size(0), 9);
  EXPECT_EQ(pad.grid_size(1), 13);
  EXPECT_EQ(pad.virtual_count, 9 * 13 - 5 * 9);
  ASSERT_EQ(pad.points.cols(), 4 + pad.virtual_count);
  EXPECT_TRUE(pad.points.leftCols(4).isApprox(p));  // true nodes first, unchanged
  for (Eigen::Index i = 4; i < pad.points.cols(); ++i) {
    EXPECT_EQ(pad.is_virtual(i), 1);
    const double x = pad.points(0, i), y = pad.points(1, i);
    EXPECT_TRUE(x <= -0.25 + 1e-12 || x >= 1.25 - 1e-12 || y <= -0.25 + 1e-12 || y >= 2.25 - 1e-12);
    // On the exact grid: coordinates are multiples of the spacing from the origin (−0.5, −0.5).
    EXPECT_NEAR(std::remainder(x + 0.5, 0.25), 0.0, 1e-12);
    EXPECT_NEAR(std::remainder(y + 0.5, 0.25), 0.0, 1e-12);
  }
  // With jitter: same nodes, each within ±jitter·s of its grid position, and the outer faces of the
  // padded box keep their coordinate (the mesh boundary stays the box).
  opt.jitter = 0.3;
  const hhd::Padded jit = hhd::pad_with_virtual_nodes(p, d, opt);
  ASSERT_EQ(jit.virtual_count, pad.virtual_count);
  EXPECT_LE((jit.points - pad.points).cwiseAbs().maxCoeff(), 0.3 * 0.25 + 1e-12);
  EXPECT_GT((jit.points - pad.points).cwiseAbs().maxCoeff(), 0.0);
  for (Eigen::Index i = 4; i < jit.points.cols(); ++i)
    for (int a = 0; a < 2; ++a) {
      const double lo = -0.5, hi = a == 0 ? 1.5 : 2.5;
      if (std::abs(pad.points(a, i) - lo) < 1e-12 || std::abs(pad.points(a, i) - hi) < 1e-12) {
        EXPECT_EQ(jit.points(a, i), pad.points(a, i));
      }
    }
}

// A normalised average reproduces a constant exactly, wherever the weights fall.
TEST(Padding, ConstantFieldIsReproduced) {
  const Eigen::MatrixXd p = cloud(3, 300, 1, 0.04);
  const Eigen::MatrixXd d = Eigen::Vector3d(1e-5, -2e-5, 3e-6).replicate(1, p.cols());
  hhd::VirtualOptions opt;
  opt.distance = 0.01;
  opt.spacing = 0.002;
  opt.radius = 0.02;
  const hhd::Padded pad = hhd::pad_with_virtual_nodes(p, d, opt);
  for (Eigen::Index i = p.cols(); i < pad.points.cols(); ++i)
    EXPECT_LT((pad.displacement.col(i) - d.col(0)).norm(), 1e-15);
}

// The grid evaluation (multilinear deposit + separable convolution) against the direct sum of the
// defining formula, at every (jittered) virtual node: relative error O((s/σ)²); measured 1.4e-3
// (2D, s/σ = 0.1) and 6.6e-3 (3D, s/σ = 0.2).
TEST(Padding, GridAverageMatchesTheDefinition) {
  for (int dim : {2, 3}) {
    const Eigen::MatrixXd p = cloud(dim, 400, 2, 0.04);
    Eigen::MatrixXd d(dim, p.cols());
    for (Eigen::Index i = 0; i < p.cols(); ++i)
      for (int a = 0; a < dim; ++a) d(a, i) = std::sin(100 * p(a, i) + a) * 1e-5;
    hhd::VirtualOptions opt;
    opt.distance = 0.008;
    opt.spacing = dim == 2 ? 0.001 : 0.002;
    opt.radius = 0.03;  // σ = 10 s (2D), 5 s (3D)
    const hhd::Padded pad = hhd::pad_with_virtual_nodes(p, d, opt);
    const Eigen::MatrixXd virt = pad.points.rightCols(pad.virtual_count);
    const Eigen::MatrixXd direct = hhd::gaussian_average_direct(p, d, virt, opt.radius);
    const double err = (pad.displacement.rightCols(pad.virtual_count) - direct).cwiseAbs().maxCoeff();
    std::printf("dim %d: max |grid - direct| / max |d| = %.2e\n", dim, err / d.cwiseAbs().maxCoeff());
    EXPECT_LT(err, 1e-2 * d.cwiseAbs().maxCoeff()) << "dim " << dim;
    EXPECT_EQ(pad.virtual_without_weight, 0);
  }
}

TEST(Padding, DisabledMeansNoVirtualNodesAndBadValuesAreRejected) {
  const Eigen::MatrixXd p = cloud(3, 10, 3, 1.0);
  hhd::VirtualOptions off;
  off.enabled = false;
  const hhd::Padded pad = hhd::pad_with_virtual_nodes(p, p, off);
  EXPECT_EQ(pad.virtual_count, 0);
  EXPECT_EQ(pad.points.cols(), 10);
  hhd::VirtualOptions bad;
  bad.spacing = -1;
  EXPECT_THROW(hhd::pad_with_virtual_nodes(p, p, bad), InputError);
}

}  // namespace
}  // namespace gh::test
