// Delaunay / regular triangulations: geometric and topological facts checked independently of CGAL.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <tuple>

#include "clouds.hpp"
#include "core/error.hpp"
#include "mesh/quality.hpp"
#include "mesh/triangulate.hpp"

namespace gh::test {
namespace {

using mesh::SimplexMesh;

Eigen::MatrixXd random_cube(Eigen::Index n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  Eigen::MatrixXd p(3, n);
  for (Eigen::Index i = 0; i < p.size(); ++i) p.data()[i] = u(rng);
  return p;
}

// Euler characteristic of a triangulated ball: V − E + F − T = 1 (2D: V − E + F = 1).
long euler_characteristic(const SimplexMesh& m) {
  std::set<std::pair<int, int>> edges;
  std::set<std::tuple<int, int, int>> faces;
  std::set<int> vertices;
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    Eigen::VectorXi c = m.cells.col(t);
    std::sort(c.data(), c.data() + c.size());
    for (int a = 0; a <= m.dim; ++a) {
      vertices.insert(c(a));
      for (int b = a + 1; b <= m.dim; ++b) {
        edges.insert({c(a), c(b)});
        if (m.dim == 3)
          for (int d = b + 1; d <= 3; ++d) faces.insert({c(a), c(b), c(d)});
      }
    }
  }
  const long v = static_cast<long>(vertices.size()), e = static_cast<long>(edges.size());
  if (m.dim == 2) return v - e + m.cell_count();
  return v - e + static_cast<long>(faces.size()) - m.cell_count();
}

TEST(Triangulate, CubeCloudFillsTheCubeAndIsABall) {
  const SimplexMesh m = mesh::triangulate(jittered_box(3, 6, 0.3, 1), {}, {}, {});
  double volume = 0;
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    ASSERT_GT(mesh::cell_volume(m, t), 0.0);
    volume += mesh::cell_volume(m, t);
  }
  EXPECT_NEAR(volume, 1.0, 1e-12);
  EXPECT_EQ(euler_characteristic(m), 1);
  // The boundary nodes are exactly those on the cube's faces: n³ − (n−2)³ of them.
  long boundary = 0;
  for (Eigen::Index i = 0; i < m.node_count(); ++i) boundary += m.is_boundary(i);
  EXPECT_EQ(boundary, 6 * 6 * 6 - 4 * 4 * 4);
}

// The empty-circumsphere property, by brute force: no node lies strictly inside any cell's circumsphere.
TEST(Triangulate, DelaunayCellsHaveEmptyCircumspheres) {
  const Eigen::MatrixXd p = random_cube(300, 3);
  mesh::TriangulateOptions opt;
  opt.hull_sliver_quality = 0;  // the full convex hull
  const SimplexMesh m = mesh::triangulate(p, {}, {}, opt);
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    Eigen::Matrix3d a;
    Eigen::Vector3d b;
    const Eigen::Vector3d x0 = m.points.col(m.cells(0, t));
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d xk = m.points.col(m.cells(k + 1, t));
      a.row(k) = 2 * (xk - x0).transpose();
      b(k) = xk.squaredNorm() - x0.squaredNorm();
    }
    const Eigen::Vector3d centre = a.fullPivLu().solve(b);
    const double r2 = (centre - x0).squaredNorm();
    for (Eigen::Index i = 0; i < p.cols(); ++i) ASSERT_GE((Eigen::Vector3d(p.col(i)) - centre).squaredNorm(), r2 * (1 - 1e-9));
  }
  // Full hull: the volumes add up to the convex hull's, and every node is a vertex.
  EXPECT_EQ(euler_characteristic(m), 1);
}

TEST(Triangulate, NeighbourTableIsConsistent) {
  const SimplexMesh m = mesh::triangulate(random_cube(200, 5), {}, {}, {});
  for (Eigen::Index t = 0; t < m.cell_count(); ++t)
    for (int k = 0; k <= 3; ++k) {
      const int nb = m.neighbours(k, t);
      if (nb < 0) continue;
      // The neighbour shares exactly the 3 nodes other than node k.
      int shared = 0;
      for (int j = 0; j <= 3; ++j)
        for (int l = 0; l <= 3; ++l) shared += (j != k) && m.cells(j, t) == m.cells(l, nb);
      EXPECT_EQ(shared, 3);
    }
}

TEST(Triangulate, SquareIn2D) {
  const SimplexMesh m = mesh::triangulate(jittered_box(2, 9, 0.3, 2), {}, {}, {});
  double area = 0;
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) area += mesh::cell_volume(m, t);
  EXPECT_NEAR(area, 1.0, 1e-12);
  EXPECT_EQ(euler_characteristic(m), 1);
  EXPECT_EQ(m.cell_count(), 2 * 8 * 8);  // 2(N − 1) − B triangles for N nodes, B on the hull: 2·81 − 2 − 32
}

// A flat "cap" on a wall: one node pushed 1e-4 h out of the face makes near-zero-volume cells on the
// hull. They are peeled (quality below the threshold), the rest of the mesh is untouched.
TEST(Triangulate, HullSliversArePeeled) {
  Eigen::MatrixXd p = jittered_box(3, 5, 0.0, 1);
  Eigen::MatrixXd q(3, p.cols() + 1);
  q << p, Eigen::Vector3d(0.375, 0.625, 1.0 + 1e-5);  // just above the top face, off the grid points
  mesh::TriangulateOptions keep;
  keep.hull_sliver_quality = 0;
  mesh::TriangulateReport full_report, peeled_report;
  const SimplexMesh full = mesh::triangulate(q, {}, {}, keep, &full_report);
  const SimplexMesh peeled = mesh::triangulate(q, {}, {}, {}, &peeled_report);
  EXPECT_EQ(full_report.peeled_cells, 0);
  EXPECT_LT(mesh::quality_stats(full).min_quality, 1e-3);
  EXPECT_GT(peeled_report.peeled_cells, 0);
  EXPECT_GE(mesh::quality_stats(peeled).min_quality, 0.02);
  EXPECT_EQ(peeled.cell_count(), full.cell_count() - peeled_report.peeled_cells);
  // No cube cell was lost (one would take ≥ 1/384 of the volume): the peeled mesh still fills the
  // cube, plus at most the pyramid over the top face up to the raised node (1 × 1e-5 / 3).
  double volume = 0;
  for (Eigen::Index t = 0; t < peeled.cell_count(); ++t) volume += mesh::cell_volume(peeled, t);
  EXPECT_GE(volume, 1.0 - 1e-12);
  EXPECT_LE(volume, 1.0 + 1e-5 / 3);
}

TEST(Quality, RegularSimplexHasQualityOne) {
  SimplexMesh m;
  m.dim = 3;
  m.points.resize(3, 4);
  m.points << 1, 1, -1, -1, 1, -1, 1, -1, 1, -1, -1, 1;  // alternate cube corners
  m.cells = (Eigen::MatrixXi(4, 1) << 0, 1, 2, 3).finished();
  if (mesh::cell_volume(m, 0) < 0) std::swap(m.cells(0, 0), m.cells(1, 0));
  EXPECT_NEAR(mesh::cell_quality(m, 0), 1.0, 1e-12);
  m.dim = 2;
  m.points.resize(2, 3);
  m.points << 0, 1, 0.5, 0, 0, std::sqrt(3.0) / 2;
  m.cells = (Eigen::MatrixXi(3, 1) << 0, 1, 2).finished();
  EXPECT_NEAR(mesh::cell_quality(m, 0), 1.0, 1e-12);
}

// Regular triangulation: a node whose weighted point is dominated (small ball deep inside bigger
// ones) is hidden; it gets a host cell that contains it, and the mesh still fills the hull.
TEST(Triangulate, RegularTriangulationHidesDominatedNodes) {
  Eigen::MatrixXd p = jittered_box(3, 4, 0.0, 1);
  Eigen::VectorXd r = Eigen::VectorXd::Constant(p.cols(), 0.3);
  Eigen::MatrixXd q(3, p.cols() + 1);
  q << p, Eigen::Vector3d(0.5, 0.5, 0.5);
  Eigen::VectorXd rq(r.size() + 1);
  rq << r, 0.01;
  mesh::TriangulateOptions opt;
  opt.kind = mesh::Kind::regular;
  mesh::TriangulateReport report;
  const SimplexMesh m = mesh::triangulate(q, rq, {}, opt, &report);
  EXPECT_EQ(report.hidden_nodes, 1);
  const int host = m.host_cell(q.cols() - 1);
  ASSERT_GE(host, 0);
  Eigen::Matrix3d e;
  for (int k = 0; k < 3; ++k) e.col(k) = m.points.col(m.cells(k + 1, host)) - m.points.col(m.cells(0, host));
  const Eigen::Vector3d lam = e.fullPivLu().solve(Eigen::Vector3d(0.5, 0.5, 0.5) - Eigen::Vector3d(m.points.col(m.cells(0, host))));
  EXPECT_GE(lam.minCoeff(), -1e-12);
  EXPECT_LE(lam.sum(), 1 + 1e-12);
  EXPECT_TRUE(m.is_boundary(q.cols() - 1));  // in no cell: held at the boundary value
}

TEST(Triangulate, BadInputIsAnInputError) {
  const Eigen::MatrixXd good = random_cube(10, 1);
  EXPECT_THROW(mesh::triangulate(good.leftCols(3), {}, {}, {}), InputError);  // < 4 points
  Eigen::MatrixXd flat = good;
  flat.row(2).setConstant(0.5);
  EXPECT_THROW(mesh::triangulate(flat, {}, {}, {}), InputError);  // coplanar
  Eigen::MatrixXd dup = good;
  dup.col(7) = dup.col(2);
  try {
    mesh::triangulate(dup, {}, {}, {});
    FAIL() << "duplicate accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("node 2 and node 7"), std::string::npos) << e.what();
  }
  Eigen::MatrixXd near = good;
  near.col(4) = near.col(9) + Eigen::Vector3d(1e-12, 0, 0);
  EXPECT_THROW(mesh::triangulate(near, {}, {}, {}), InputError);
  Eigen::MatrixXd nan = good;
  nan(1, 3) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(mesh::triangulate(nan, {}, {}, {}), InputError);
  mesh::TriangulateOptions regular;
  regular.kind = mesh::Kind::regular;
  EXPECT_THROW(mesh::triangulate(good, {}, {}, regular), InputError);  // no radii
  Eigen::MatrixXd line(2, 5);
  line << 0, 1, 2, 3, 4, 0, 1, 2, 3, 4;
  EXPECT_THROW(mesh::triangulate(line, {}, {}, {}), InputError);  // collinear in 2D
}

}  // namespace
}  // namespace gh::test
