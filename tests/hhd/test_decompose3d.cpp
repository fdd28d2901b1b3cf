// 3D decomposition on jittered-grid Delaunay meshes of the unit cube against manufactured fields.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../mesh/clouds.hpp"
#include "fields.hpp"
#include "hhd/decompose.hpp"
#include "mesh/triangulate.hpp"

namespace gh::test {
namespace {

mesh::SimplexMesh cube_mesh(int n, unsigned seed = 7) {
  return mesh::triangulate(jittered_box(3, n, 0.25, seed), {}, {}, {});
}

struct Errors {
  double h, gradu, curlv, harmonic;
  double cos_uv, cos_uh, cos_vh, gap;
};

// Decomposes ∇φ + wall_curl + harmonic on an n³ cloud; returns each part's relative error.
Errors sum_errors(int n) {
  const mesh::SimplexMesh m = cube_mesh(n);
  const Eigen::MatrixXd g = sample_at_centroids(m, grad_phi3), r = sample_at_centroids(m, wall_curl3),
                        h = sample_at_centroids(m, harmonic3);
  const hhd::Decomposition d = hhd::decompose_field(m, g + r + h, {});
  const auto& dg = d.diagnostics;
  return {1.0 / (n - 1), relative_error(d.volume, d.grad_u, g), relative_error(d.volume, d.curl_v, r),
          relative_error(d.volume, d.harmonic, h), dg.cos_all.gradu_curlv, dg.cos_all.gradu_h, dg.cos_all.curlv_h,
          dg.energy_gap_all};
}

double rate(double e_coarse, double e_fine, double h_coarse, double h_fine) {
  return std::log(e_coarse / e_fine) / std::log(h_coarse / h_fine);
}

TEST(Decompose3D, GradientOfPotentialVanishingOnBoundaryLandsInGradU) {
  const mesh::SimplexMesh m = cube_mesh(13);
  const Eigen::MatrixXd g = sample_at_centroids(m, grad_phi3);
  const hhd::Decomposition d = hhd::decompose_field(m, g, {});
  EXPECT_LT(relative_error(d.volume, d.grad_u, g), 0.2);
  // The curl part of a gradient is zero in the continuum; discretely only O(h).
  EXPECT_LT(relative_norm(d.volume, d.curl_v, g), 0.1);
  EXPECT_LT(relative_norm(d.volume, d.harmonic, g), 0.2);
}

TEST(Decompose3D, CompactDivergenceFreeFieldLandsInCurlV) {
  const mesh::SimplexMesh m = cube_mesh(13);
  const Eigen::MatrixXd r = sample_at_centroids(m, bump_curl3);
  const hhd::Decomposition d = hhd::decompose_field(m, r, {});
  EXPECT_LT(relative_error(d.volume, d.curl_v, r), 0.3);
  EXPECT_LT(relative_norm(d.volume, d.grad_u, r), 0.1);
}

TEST(Decompose3D, ConstantFieldIsHarmonic) {
  const mesh::SimplexMesh m = cube_mesh(9);
  const Eigen::MatrixXd c = sample_at_centroids(m, [](const Eigen::VectorXd&) -> Eigen::VectorXd { return Eigen::Vector3d(1, -2, 0.5); });
  const hhd::Decomposition d = hhd::decompose_field(m, c, {});
  // A constant has zero weak divergence and curl at every interior node, so both potentials vanish
  // (up to boundary rows, which are not solved for).
  EXPECT_LT(relative_norm(d.volume, d.grad_u, c), 1e-10);
  EXPECT_LT(relative_norm(d.volume, d.curl_v, c), 1e-10);
  EXPECT_LT(relative_error(d.volume, d.harmonic, c), 1e-10);
}

// The sum of the three parts is split back, and every error falls at first order (P1 potentials,
// P0 fields) when h halves. The curl part is the trap field: its potential is non-zero on the
// z-faces, so the naive all-Dirichlet v would stall near 50 % error here.
TEST(Decompose3D, SumSplitsBackAtFirstOrderIncludingTheWallTrap) {
  const Errors coarse = sum_errors(9), mid = sum_errors(13), fine = sum_errors(17);
  for (const Errors& e : {coarse, mid, fine})
    std::printf("h=1/%.0f  grad_u %.4f  curl_v %.4f  h %.4f  cos(u,v) %.1e cos(u,h) %.1e cos(v,h) %.1e gap %.1e\n",
                1 / e.h, e.gradu, e.curlv, e.harmonic, e.cos_uv, e.cos_uh, e.cos_vh, e.gap);
  const double ru = rate(coarse.gradu, fine.gradu, coarse.h, fine.h);
  const double rv = rate(coarse.curlv, fine.curlv, coarse.h, fine.h);
  const double rh = rate(coarse.harmonic, fine.harmonic, coarse.h, fine.h);
  std::printf("rates (h 1/8 -> 1/16): grad_u %.2f  curl_v %.2f  harmonic %.2f\n", ru, rv, rh);
  EXPECT_GT(ru, 0.8);
  EXPECT_GT(rv, 0.8);
  EXPECT_GT(rh, 0.8);
  EXPECT_LT(fine.curlv, 0.15);  // the trap would stay near 0.5
  // ∇u ⟂ ∇×v exactly (Hirani's identity with u = 0 on ∂Ω) and ∇u ⟂ h (Galerkin); ∇×v ⟂ h only
  // up to ‖∇·v‖², which vanishes as O(h²).
  EXPECT_LT(std::abs(fine.cos_uv), 1e-9);
  EXPECT_LT(std::abs(fine.cos_uh), 1e-9);
  EXPECT_LT(std::abs(fine.cos_vh), std::abs(coarse.cos_vh));
  EXPECT_GT(rate(std::abs(coarse.cos_vh), std::abs(fine.cos_vh), coarse.h, fine.h), 1.5);
}

// The naive alternative (all of v = 0 on the boundary) does not converge on the trap field: this
// pins down that the box conditions are what makes the previous test pass.
TEST(Decompose3D, FullDirichletVectorPotentialStallsOnTheTrapField) {
  for (int n : {9, 17}) {
    const mesh::SimplexMesh m = cube_mesh(n);
    const Eigen::MatrixXd r = sample_at_centroids(m, wall_curl3);
    const hhd::P1Geometry geo = hhd::p1_geometry(m);
    const hhd::SparseMatrix L = hhd::stiffness(m, geo);
    const Eigen::MatrixXd b = hhd::weak_curl_rhs(m, geo, r);
    hhd::DirichletSolver all_fixed(L, m.is_boundary, 3, {});
    Eigen::MatrixXd v(3, m.node_count());
    for (int a = 0; a < 3; ++a) v.row(a) = all_fixed.solve(b.row(a).transpose(), "v", nullptr).transpose();
    const double err = relative_error(geo.volume, hhd::cell_curl(m, geo, v), r);
    std::printf("full-Dirichlet v, h=1/%d: curl error %.3f\n", n - 1, err);
    EXPECT_GT(err, 0.4);
  }
}

// Moving the cloud, or turning it by 90° about z (which maps the box to itself, as the box
// conditions need), moves the decomposition with it.
TEST(Decompose3D, TranslationAndQuarterTurnInvariance) {
  const Eigen::MatrixXd p = jittered_box(3, 9, 0.25, 3);
  Eigen::MatrixXd disp(3, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) disp.col(i) = grad_phi3(p.col(i)) + wall_curl3(p.col(i)) + harmonic3(p.col(i));
  hhd::Options opt;
  opt.virtual_nodes.enabled = false;
  const hhd::Result base = hhd::decompose({p, disp, {}}, opt);
  Eigen::Matrix3d rot;
  rot << 0, -1, 0, 1, 0, 0, 0, 0, 1;
  const Eigen::Vector3d shift(10.0, -3.0, 2.5);
  const Eigen::MatrixXd p2 = (rot * p).colwise() + shift;
  const hhd::Result moved = hhd::decompose({p2, rot * disp, {}}, opt);
  ASSERT_EQ(base.mesh.node_count(), moved.mesh.node_count());
  const double scale = base.hhd.u.cwiseAbs().maxCoeff();
  EXPECT_LT((base.hhd.u - moved.hhd.u).cwiseAbs().maxCoeff(), 1e-9 * scale);
  // v is a pseudovector; under a proper rotation it turns like a vector.
  EXPECT_LT((rot * base.hhd.v - moved.hhd.v).cwiseAbs().maxCoeff(), 1e-9 * base.hhd.v.cwiseAbs().maxCoeff());
}

// The four AMG systems solved two at a time (setups one at a time, solves overlapping) give the
// same bits as one after the other, and the same solver reports in the same order.
TEST(Decompose3D, ConcurrentAmgSystemsMatchSequential) {
  const mesh::SimplexMesh m = cube_mesh(13);
  const Eigen::MatrixXd xi = sample_at_centroids(m, grad_phi3) + sample_at_centroids(m, wall_curl3);
  hhd::SolverOptions one, two;
  one.kind = two.kind = hhd::SolverKind::amg;
  one.concurrent_systems = 1;
  two.concurrent_systems = 2;
  const hhd::Decomposition a = hhd::decompose_field(m, xi, one);
  for (int run = 0; run < 3; ++run) {
    const hhd::Decomposition b = hhd::decompose_field(m, xi, two);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.v, b.v);
    ASSERT_EQ(b.solves.size(), 4u);
    for (std::size_t k = 0; k < 4; ++k) {
      EXPECT_EQ(a.solves[k].name, b.solves[k].name);
      EXPECT_EQ(b.solves[k].method, "boomeramg-pcg");
      EXPECT_EQ(a.solves[k].iterations, b.solves[k].iterations);
    }
  }
}

}  // namespace
}  // namespace gh::test
