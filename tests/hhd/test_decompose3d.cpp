// 3D decomposition on jittered-grid Delaunay meshes of the unit cube against manufactured fields.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include <Eigen/Geometry>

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
Errors sum_errors(int n, bool curl_curl_refinement = true) {
  const mesh::SimplexMesh m = cube_mesh(n);
  const Eigen::MatrixXd g = sample_at_centroids(m, grad_phi3), r = sample_at_centroids(m, wall_curl3),
                        h = sample_at_centroids(m, harmonic3);
  hhd::SolverOptions solver;
  solver.curl_curl_refinement = curl_curl_refinement;
  const hhd::Decomposition d = hhd::decompose_field(m, g + r + h, solver);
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
  // ∇u ⟂ ∇×v exactly (∫∇u·∇×v = ∮u n·∇×v = 0 with u = 0 on ∂Ω), ∇u ⟂ h (Galerkin for u) and,
  // with the curl–curl refinement, ∇×v ⟂ h (Galerkin for v): all three to solver tolerance, and
  // then the energies add up: ‖ξ‖² = ‖∇u‖² + ‖∇×v‖² + ‖h‖².
  for (const Errors& e : {coarse, mid, fine}) {
    EXPECT_LT(std::abs(e.cos_uv), 1e-9);
    EXPECT_LT(std::abs(e.cos_uh), 1e-9);
    EXPECT_LT(std::abs(e.cos_vh), 1e-9);
    EXPECT_LT(std::abs(e.gap), 1e-9);
  }
}

// The per-component Poisson solves alone minimise ‖∇×v − ξ‖² + ‖∇·v‖²: their ∇×v is orthogonal
// to h only up to ‖∇·v‖² = ⟨∇×v, h⟩, which vanishes as O(h²), and fits ξ no better than the
// refined one (which minimises ‖∇×v − ξ‖² itself over the same space).
TEST(Decompose3D, ComponentSolvesAloneAreOrthogonalOnlyToSecondOrder) {
  const Errors coarse = sum_errors(9, false), fine = sum_errors(17, false);
  const Errors refined = sum_errors(17, true);
  std::printf("without refinement: cos(v,h) %.2e (h=1/8), %.2e (h=1/16); curl_v error %.4f vs %.4f refined\n", coarse.cos_vh,
              fine.cos_vh, fine.curlv, refined.curlv);
  EXPECT_GT(std::abs(fine.cos_vh), 1e-4);  // far from solver tolerance
  EXPECT_GT(rate(std::abs(coarse.cos_vh), std::abs(fine.cos_vh), coarse.h, fine.h), 1.5);
  EXPECT_LE(refined.curlv, fine.curlv);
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

// On an axis-aligned cube the hull conditions (vertex normals, creases at 30°) admit exactly the
// box conditions' fields: face nodes carry their normal component, edge and corner nodes v = 0.
// Both then solve the same minimisation, so they agree to solver tolerance.
TEST(Decompose3D, HullConditionsOnACubeAreTheBoxConditions) {
  const mesh::SimplexMesh m = cube_mesh(9);
  const hhd::VectorPotentialSpace box = hhd::box_space(m, hhd::classify_box_boundary(m));
  const hhd::VectorPotentialSpace hull = hhd::hull_space(m, 30.0 * M_PI / 180.0);
  int normal_nodes = 0;
  for (Eigen::Index i = 0; i < m.node_count(); ++i) {
    for (int a = 0; a < 3; ++a) {
      const bool box_free = !box.fixed[static_cast<std::size_t>(a)](i);
      const bool hull_free = !hull.fixed[static_cast<std::size_t>(a)](i) || (hull.normal_dof(i) && std::abs(hull.normal(a, i)) > 1 - 1e-12);
      EXPECT_EQ(box_free, hull_free) << "node " << i << " component " << a;
    }
    normal_nodes += hull.normal_dof(i);
  }
  EXPECT_EQ(normal_nodes, 6 * 7 * 7);  // the face nodes off the cube's edges
  EXPECT_EQ(box.unknowns(), hull.unknowns());
  const Eigen::MatrixXd xi = sample_at_centroids(m, grad_phi3) + sample_at_centroids(m, wall_curl3) + sample_at_centroids(m, harmonic3);
  hhd::BoundaryOptions on_hull;
  on_hull.vector = hhd::VectorBoundary::hull;
  hhd::SolverOptions refined;
  refined.curl_curl_refinement = true;
  const hhd::Decomposition a = hhd::decompose_field(m, xi, refined), b = hhd::decompose_field(m, xi, {}, on_hull);
  EXPECT_LT(relative_error(a.volume, b.curl_v, a.curl_v), 1e-7);
  EXPECT_LT(relative_error(a.volume, b.harmonic, a.harmonic), 1e-7);
  EXPECT_EQ(a.u, b.u);
}

// With the hull conditions the decomposition turns with the input under any rotation (the box
// conditions only under the box's own symmetries: they are not invariant, as shown), and the
// three parts stay orthogonal to solver tolerance.
TEST(Decompose3D, HullConditionsAreInvariantUnderAnyRotation) {
  const Eigen::MatrixXd p = jittered_box(3, 9, 0.25, 3);
  Eigen::MatrixXd disp(3, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i) disp.col(i) = grad_phi3(p.col(i)) + wall_curl3(p.col(i)) + harmonic3(p.col(i));
  const Eigen::Matrix3d rot = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::MatrixXd p2 = (rot * p).colwise() + Eigen::Vector3d(0.3, -2.0, 1.0);
  auto max_difference = [&](hhd::VectorBoundary boundary) {
    hhd::Options opt;
    opt.virtual_nodes.enabled = false;
    opt.boundary.vector = boundary;
    const hhd::Result base = hhd::decompose({p, disp, {}}, opt), turned = hhd::decompose({p2, rot * disp, {}}, opt);
    EXPECT_EQ(base.mesh.cell_count(), turned.mesh.cell_count());
    if (boundary == hhd::VectorBoundary::hull) {
      const auto& c = turned.hhd.diagnostics.cos_all;
      EXPECT_LT(std::abs(c.gradu_curlv), 1e-9);
      EXPECT_LT(std::abs(c.gradu_h), 1e-9);
      EXPECT_LT(std::abs(c.curlv_h), 1e-9);
      EXPECT_LT(std::abs(turned.hhd.diagnostics.energy_gap_all), 1e-9);
    }
    // Cells come out in another order: compare the cell fields through the sorted cell node lists.
    auto key = [](const mesh::SimplexMesh& m, Eigen::Index t) {
      std::array<int, 4> k{m.cells(0, t), m.cells(1, t), m.cells(2, t), m.cells(3, t)};
      std::sort(k.begin(), k.end());
      return k;
    };
    std::map<std::array<int, 4>, Eigen::Index> where;
    for (Eigen::Index t = 0; t < turned.mesh.cell_count(); ++t) where[key(turned.mesh, t)] = t;
    double diff = 0, scale = 0;
    for (Eigen::Index t = 0; t < base.mesh.cell_count(); ++t) {
      const auto it = where.find(key(base.mesh, t));
      if (it == where.end()) return 1.0;  // a different triangulation
      diff = std::max(diff, (rot * base.hhd.curl_v.col(t) - turned.hhd.curl_v.col(it->second)).norm());
      scale = std::max(scale, base.hhd.curl_v.col(t).norm());
    }
    return diff / scale;
  };
  const double hull = max_difference(hhd::VectorBoundary::hull), box = max_difference(hhd::VectorBoundary::box);
  std::printf("curl v after a rotation by 0.7 rad: max difference / max |curl v|: hull %.1e, box %.1e\n", hull, box);
  EXPECT_LT(hull, 1e-6);
  EXPECT_GT(box, 1e-2);
}

// The four AMG systems solved two at a time (setups one at a time, solves overlapping) give the
// same bits as one after the other, and the same solver reports in the same order; so does the
// curl–curl refinement that follows them.
TEST(Decompose3D, ConcurrentAmgSystemsMatchSequential) {
  const mesh::SimplexMesh m = cube_mesh(13);
  const Eigen::MatrixXd xi = sample_at_centroids(m, grad_phi3) + sample_at_centroids(m, wall_curl3);
  hhd::SolverOptions one, two;
  one.kind = two.kind = hhd::SolverKind::amg;
  one.curl_curl_refinement = two.curl_curl_refinement = true;
  one.concurrent_systems = 1;
  two.concurrent_systems = 2;
  const hhd::Decomposition a = hhd::decompose_field(m, xi, one);
  for (int run = 0; run < 3; ++run) {
    const hhd::Decomposition b = hhd::decompose_field(m, xi, two);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.v, b.v);
    ASSERT_EQ(b.solves.size(), 5u);  // u, v_x, v_y, v_z, then the curl–curl refinement of v
    for (std::size_t k = 0; k < 5; ++k) {
      EXPECT_EQ(a.solves[k].name, b.solves[k].name);
      EXPECT_EQ(b.solves[k].method, k < 4 ? "boomeramg-pcg" : "pcg-curlcurl");
      EXPECT_EQ(a.solves[k].iterations, b.solves[k].iterations);
    }
  }
}

}  // namespace
}  // namespace gh::test
