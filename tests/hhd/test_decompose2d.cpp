// 2D decomposition (u and the stream function ψ, both zero on the boundary) on jittered-grid
// Delaunay meshes of the unit square against manufactured fields.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>

#include "../mesh/clouds.hpp"
#include "fields.hpp"
#include "hhd/decompose.hpp"
#include "mesh/triangulate.hpp"

namespace gh::test {
namespace {

mesh::SimplexMesh square_mesh(int n, unsigned seed = 11) {
  return mesh::triangulate(jittered_box(2, n, 0.3, seed), {}, {}, {});
}

TEST(Decompose2D, GradientLandsInGradU) {
  const mesh::SimplexMesh m = square_mesh(33);
  const Eigen::MatrixXd g = sample_at_centroids(m, grad_phi2);
  const hhd::Decomposition d = hhd::decompose_field(m, g, {});
  EXPECT_LT(relative_error(d.volume, d.grad_u, g), 0.06);
  EXPECT_LT(relative_norm(d.volume, d.curl_v, g), 0.03);
}

TEST(Decompose2D, CompactVortexLandsInCurlVAndIsAMaximumOfPsi) {
  const mesh::SimplexMesh m = square_mesh(33);
  const Eigen::MatrixXd r = sample_at_centroids(m, bump_curl2);
  const hhd::Decomposition d = hhd::decompose_field(m, r, {});
  EXPECT_LT(relative_error(d.volume, d.curl_v, r), 0.12);
  EXPECT_LT(relative_norm(d.volume, d.grad_u, r), 0.03);
  // ψ ≈ b(|x − c|) > 0, peaked at the centre; its discrete maximum must sit within two cells of it.
  Eigen::Index imax = 0;
  d.v.row(0).maxCoeff(&imax);
  EXPECT_LT((m.points.col(imax) - Eigen::Vector2d(0.5, 0.5)).norm(), 2.0 / 32);
  EXPECT_NEAR(d.v(0, imax), 1.0, 0.05);  // b(0) = 1
}

TEST(Decompose2D, ConstantFieldIsHarmonic) {
  const mesh::SimplexMesh m = square_mesh(9);
  const Eigen::MatrixXd c = sample_at_centroids(m, [](const Eigen::VectorXd&) -> Eigen::VectorXd { return Eigen::Vector2d(0.3, -1.2); });
  const hhd::Decomposition d = hhd::decompose_field(m, c, {});
  EXPECT_LT(relative_error(d.volume, d.harmonic, c), 1e-10);
}

struct Errors {
  double h, gradu, curlv, harmonic, cos_uv, cos_uh, cos_vh, gap;
};
Errors sum_errors(int n) {
  const mesh::SimplexMesh m = square_mesh(n);
  const Eigen::MatrixXd g = sample_at_centroids(m, grad_phi2), r = sample_at_centroids(m, wall_curl2),
                        h = sample_at_centroids(m, harmonic2);
  const hhd::Decomposition d = hhd::decompose_field(m, g + r + h, {});
  const auto& dg = d.diagnostics;
  return {1.0 / (n - 1), relative_error(d.volume, d.grad_u, g), relative_error(d.volume, d.curl_v, r),
          relative_error(d.volume, d.harmonic, h), dg.cos_all.gradu_curlv, dg.cos_all.gradu_h, dg.cos_all.curlv_h,
          dg.energy_gap_all};
}

// In 2D all three parts are exactly orthogonal (u = ψ = 0 on ∂Ω), so the energy gap is round-off.
TEST(Decompose2D, SumSplitsBackAtFirstOrderAndExactlyOrthogonal) {
  const Errors coarse = sum_errors(17), fine = sum_errors(65);
  for (const Errors& e : {coarse, fine})
    std::printf("h=1/%.0f  grad_u %.4f  curl_v %.4f  h %.4f  cos %.1e %.1e %.1e gap %.1e\n", 1 / e.h, e.gradu, e.curlv,
                e.harmonic, e.cos_uv, e.cos_uh, e.cos_vh, e.gap);
  auto rate = [&](double a, double b) { return std::log(a / b) / std::log(coarse.h / fine.h); };
  std::printf("rates (h 1/16 -> 1/64): grad_u %.2f  curl_v %.2f  harmonic %.2f\n", rate(coarse.gradu, fine.gradu),
              rate(coarse.curlv, fine.curlv), rate(coarse.harmonic, fine.harmonic));
  EXPECT_GT(rate(coarse.gradu, fine.gradu), 0.85);
  EXPECT_GT(rate(coarse.curlv, fine.curlv), 0.85);
  EXPECT_GT(rate(coarse.harmonic, fine.harmonic), 0.85);
  for (double c : {fine.cos_uv, fine.cos_uh, fine.cos_vh}) EXPECT_LT(std::abs(c), 1e-9);
  EXPECT_LT(std::abs(fine.gap), 1e-9);
}

// The direct and AMG solvers solve the same systems: their potentials agree to the AMG tolerance.
TEST(Decompose2D, DirectAndAmgAgree) {
  const mesh::SimplexMesh m = square_mesh(41);
  const Eigen::MatrixXd xi = sample_at_centroids(m, [](const Eigen::VectorXd& x) -> Eigen::VectorXd {
    return grad_phi2(x) + wall_curl2(x) + harmonic2(x);
  });
  hhd::SolverOptions direct, amg;
  direct.kind = hhd::SolverKind::direct;
  amg.kind = hhd::SolverKind::amg;
  amg.tolerance = 1e-12;
  const hhd::Decomposition a = hhd::decompose_field(m, xi, direct), b = hhd::decompose_field(m, xi, amg);
  EXPECT_EQ(a.solves[0].method, "cholmod");
  EXPECT_EQ(b.solves[0].method, "boomeramg-pcg");
  EXPECT_GT(b.solves[0].iterations, 0);
  EXPECT_LT((a.u - b.u).norm(), 1e-9 * a.u.norm());
  EXPECT_LT((a.v - b.v).norm(), 1e-9 * a.v.norm());
}

// Rotation by an arbitrary angle plus a translation: u is unchanged, ψ is unchanged (a scalar in
// 2D), and the cell parts turn with the field. 2D conditions do not depend on the axes.
TEST(Decompose2D, RotationAndTranslationInvariance) {
  const Eigen::MatrixXd p = jittered_box(2, 17, 0.3, 5);
  Eigen::MatrixXd disp(2, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) disp.col(i) = grad_phi2(p.col(i)) + wall_curl2(p.col(i)) + harmonic2(p.col(i));
  hhd::Options opt;
  opt.virtual_nodes.enabled = false;
  // After the rotation the boundary nodes are no longer exactly collinear, so the hull gains
  // needle triangles; the default peeling removes them and both meshes are the same again.
  const hhd::Result base = hhd::decompose({p, disp, {}}, opt);
  const Eigen::Matrix2d rot = Eigen::Rotation2Dd(0.7).toRotationMatrix();
  const Eigen::MatrixXd p2 = (rot * p).colwise() + Eigen::Vector2d(-4.0, 17.0);
  const hhd::Result moved = hhd::decompose({p2, rot * disp, {}}, opt);
  EXPECT_LT((base.hhd.u - moved.hhd.u).cwiseAbs().maxCoeff(), 1e-8 * base.hhd.u.cwiseAbs().maxCoeff());
  EXPECT_LT((base.hhd.v - moved.hhd.v).cwiseAbs().maxCoeff(), 1e-8 * base.hhd.v.cwiseAbs().maxCoeff());
  const auto& bd = base.hhd.diagnostics.norms_all;
  const auto& md = moved.hhd.diagnostics.norms_all;
  EXPECT_NEAR(bd.gradu, md.gradu, 1e-9 * bd.xi);
  EXPECT_NEAR(bd.curlv, md.curlv, 1e-9 * bd.xi);
  EXPECT_NEAR(bd.h, md.h, 1e-9 * bd.xi);
}

}  // namespace
}  // namespace gh::test
