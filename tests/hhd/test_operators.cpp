// The discrete operators against identities that hold exactly for P1 on any mesh.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "../mesh/clouds.hpp"
#include "hhd/affine.hpp"
#include "hhd/operators.hpp"
#include "mesh/triangulate.hpp"

namespace gh::test {
namespace {

Eigen::MatrixXd random_nodal(Eigen::Index rows, Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  Eigen::MatrixXd x(rows, n);
  for (Eigen::Index i = 0; i < x.size(); ++i) x.data()[i] = g(rng);
  return x;
}

class Operators3D : public ::testing::Test {
 protected:
  mesh::SimplexMesh m = mesh::triangulate(jittered_box(3, 7, 0.3, 2), {}, {}, {});
  hhd::P1Geometry geo = hhd::p1_geometry(m);
};

TEST_F(Operators3D, CellVolumesFillTheCube) { EXPECT_NEAR(geo.volume.sum(), 1.0, 1e-12); }

TEST_F(Operators3D, GradientOfALinearFunctionIsExact) {
  const Eigen::Vector3d a(0.3, -1.1, 2.0);
  const Eigen::VectorXd u = (a.transpose() * m.points).transpose().array() + 4.0;
  const Eigen::MatrixXd g = hhd::cell_gradient(m, geo, u);
  EXPECT_LT((g.colwise() - a).cwiseAbs().maxCoeff(), 1e-12);
}

// Hirani, Prop. 9.3.2: Div(∇×V) = 0 and Curl(∇f) = 0 at every interior node, for any nodal V, f.
TEST_F(Operators3D, DivOfCurlAndCurlOfGradVanishAtInteriorNodes) {
  const Eigen::MatrixXd V = random_nodal(3, m.node_count(), 1);
  const Eigen::VectorXd f = random_nodal(1, m.node_count(), 2).transpose();
  const Eigen::VectorXd div_curl = hhd::weak_divergence(m, geo, hhd::cell_curl(m, geo, V));
  const Eigen::MatrixXd curl_grad = hhd::weak_curl_rhs(m, geo, hhd::cell_gradient(m, geo, f));
  const double scale = hhd::weak_divergence(m, geo, hhd::cell_gradient(m, geo, f)).cwiseAbs().maxCoeff();
  for (Eigen::Index i = 0; i < m.node_count(); ++i) {
    if (m.is_boundary(i)) continue;
    EXPECT_LT(std::abs(div_curl(i)), 1e-12 * scale);
    EXPECT_LT(curl_grad.col(i).cwiseAbs().maxCoeff(), 1e-12 * scale);
  }
}

// The curl–curl operator in one pass equals weak_curl_rhs ∘ cell_curl, and for fields vanishing on
// the boundary (H¹₀) it satisfies ∫curl v·curl w + ∫div v div w = ∫∇v:∇w: C v + D v = (L v_a)_a at
// interior nodes, D the div–div form (D v)_i = Σ_T |T| (∇·v)_T ∇φ_i.
TEST_F(Operators3D, CurlCurlPlusDivDivIsTheVectorLaplacianOnInteriorFields) {
  Eigen::MatrixXd v = random_nodal(3, m.node_count(), 4);
  const Eigen::MatrixXd c_any = hhd::apply_curl_curl(m, geo, v);
  EXPECT_LT((c_any - hhd::weak_curl_rhs(m, geo, hhd::cell_curl(m, geo, v))).norm(), 1e-12 * c_any.norm());
  for (Eigen::Index i = 0; i < m.node_count(); ++i)
    if (m.is_boundary(i)) v.col(i).setZero();
  const Eigen::MatrixXd cv = hhd::apply_curl_curl(m, geo, v);
  Eigen::MatrixXd dv = Eigen::MatrixXd::Zero(3, m.node_count());
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    double div = 0;
    for (int k = 0; k < 4; ++k) div += Eigen::Map<const Eigen::Vector3d>(geo.gradients(t) + 3 * k).dot(v.col(m.cells(k, t)));
    for (int k = 0; k < 4; ++k) dv.col(m.cells(k, t)) += geo.volume(t) * div * Eigen::Map<const Eigen::Vector3d>(geo.gradients(t) + 3 * k);
  }
  const hhd::SparseMatrix L = hhd::stiffness(m, geo);
  const Eigen::MatrixXd lv = (L * v.transpose()).transpose();
  for (Eigen::Index i = 0; i < m.node_count(); ++i)
    if (!m.is_boundary(i)) {
      EXPECT_LT((cv.col(i) + dv.col(i) - lv.col(i)).norm(), 1e-12 * lv.norm()) << "node " << i;
    }
}

// L = Gᵀ M G: applying L equals the weak divergence of the cell gradient, and L annihilates
// constants (rows sum to zero) and linear functions at interior nodes.
TEST_F(Operators3D, StiffnessIsGradTransposeMassGrad) {
  const hhd::SparseMatrix L = hhd::stiffness(m, geo);
  const Eigen::VectorXd x = random_nodal(1, m.node_count(), 3).transpose();
  EXPECT_LT((L * x - hhd::weak_divergence(m, geo, hhd::cell_gradient(m, geo, x))).norm(), 1e-12 * (L * x).norm());
  EXPECT_LT((L * Eigen::VectorXd::Ones(m.node_count())).cwiseAbs().maxCoeff(), 1e-13);
  const Eigen::VectorXd lin = m.points.row(0).transpose() - 2 * m.points.row(2).transpose();
  const Eigen::VectorXd Llin = L * lin;
  for (Eigen::Index i = 0; i < m.node_count(); ++i)
    if (!m.is_boundary(i)) {
      EXPECT_NEAR(Llin(i), 0.0, 1e-13);
    }
  EXPECT_TRUE(L.isApprox(L.transpose()));
}

// The classic cotangent formula L_ij = −½(cot α_ij + cot β_ij) on a 2D mesh, computed from angles.
TEST(Operators2D, StiffnessMatchesCotangentFormula) {
  const mesh::SimplexMesh m = mesh::triangulate(jittered_box(2, 6, 0.3, 4), {}, {}, {});
  const hhd::SparseMatrix L = hhd::stiffness(m, hhd::p1_geometry(m));
  Eigen::MatrixXd cot = Eigen::MatrixXd::Zero(m.node_count(), m.node_count());
  for (Eigen::Index t = 0; t < m.cell_count(); ++t)
    for (int k = 0; k < 3; ++k) {
      // The angle at node k is opposite the edge (k+1, k+2).
      const int o = m.cells(k, t), i = m.cells((k + 1) % 3, t), j = m.cells((k + 2) % 3, t);
      const Eigen::Vector2d a = m.points.col(i) - m.points.col(o), b = m.points.col(j) - m.points.col(o);
      const double c = a.dot(b) / std::abs(a.x() * b.y() - a.y() * b.x());
      cot(i, j) -= 0.5 * c;
      cot(j, i) -= 0.5 * c;
    }
  for (Eigen::Index i = 0; i < m.node_count(); ++i)
    for (Eigen::Index j = 0; j < m.node_count(); ++j)
      if (i != j) {
        EXPECT_NEAR(L.coeff(i, j), cot(i, j), 1e-12);
      }
}

// The stiffness-sign statistic. In 2D, Delaunay means α_ij + β_ij ≤ π at every interior edge, so
// cot α + cot β ≥ 0 and no interior-edge off-diagonal is positive, however rough the cloud (a
// boundary edge has one angle only, which may be obtuse). In 3D no such theorem holds
// and a jittered cloud has many positive entries (the notes measured about 35 %).
TEST(Operators, PositiveOffDiagonalsAppearIn3DDelaunayOnly) {
  const mesh::SimplexMesh rough2 = mesh::triangulate(jittered_box(2, 12, 0.45, 1), {}, {}, {});
  const hhd::SparseMatrix L2 = hhd::stiffness(rough2, hhd::p1_geometry(rough2));
  for (Eigen::Index i = 0; i < L2.outerSize(); ++i)
    for (hhd::SparseMatrix::InnerIterator it(L2, i); it; ++it)
      if (it.col() != i && !(rough2.is_boundary(i) && rough2.is_boundary(it.col()))) {
        EXPECT_LE(it.value(), 1e-14) << "interior edge " << i << "-" << it.col();
      }
  const mesh::SimplexMesh rough3 = mesh::triangulate(jittered_box(3, 8, 0.3, 1), {}, {}, {});
  const double f3 = hhd::stiffness_signs(hhd::stiffness(rough3, hhd::p1_geometry(rough3))).positive_offdiag_fraction;
  EXPECT_GT(f3, 0.1);
  EXPECT_LT(f3, 0.6);
}

TEST(Affine, RecoversAnExactAffineField) {
  const Eigen::MatrixXd p = random_nodal(3, 50, 9);
  Eigen::Matrix3d G;
  G << 0.01, 0.002, 0, -0.003, 0.02, 0.001, 0, 0, -0.015;
  const Eigen::Vector3d c(1e-3, -2e-3, 5e-4);
  const Eigen::MatrixXd d = (G * p).colwise() + c;
  const hhd::AffineFit fit = hhd::fit_affine(p, d);
  EXPECT_LT((fit.gradient - G).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((fit.translation - c).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT(hhd::subtract_affine(p, d, fit).cwiseAbs().maxCoeff(), 1e-14);
}

}  // namespace
}  // namespace gh::test
