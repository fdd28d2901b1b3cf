// The structured padding mesh (Delaunay around the grains, Kuhn tets of the grid elsewhere) against
// one Delaunay triangulation of the same nodes: conforming, the same true cells, the same
// decomposition on them to within the stated tolerance.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <random>

#include "core/error.hpp"
#include "hhd/decompose.hpp"
#include "hhd/operators.hpp"
#include "mesh/quality.hpp"
#include "mesh/structured.hpp"

namespace gh::test {
namespace {

using Key = std::array<int, 4>;

Key cell_key(const mesh::SimplexMesh& m, Eigen::Index t) {
  Key k{};
  for (int j = 0; j < 4; ++j) k[static_cast<std::size_t>(j)] = m.cells(j, t);
  std::sort(k.begin(), k.end());
  return k;
}

hhd::Input cloud(int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  hhd::Input in;
  in.points.resize(3, n);
  in.displacement.resize(3, n);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p(0.012 * u(rng), 0.02 * u(rng), 0.016 * u(rng));
    in.points.col(i) = p;
    const double x = p.x() / 0.012 - 0.5, y = p.y() / 0.02 - 0.5, z = p.z() / 0.016 - 0.5;
    const double g = std::exp(-(x * x + y * y) / 0.05);
    in.displacement.col(i) = 1e-5 * Eigen::Vector3d(0.5 * y - 2 * y * g + 0.1 * (u(rng) - 0.5), -0.2 * y + 2 * x * g,
                                                    0.1 * std::sin(3 * x) + 0.3 * z);
  }
  return in;
}

hhd::Options padded_options(hhd::PaddingMesh kind) {
  hhd::Options o;
  o.padding_mesh = kind;
  o.virtual_nodes.distance = 0.006;
  o.virtual_nodes.spacing = 0.001;
  o.virtual_nodes.radius = 0.012;
  o.virtual_nodes.jitter = 0;  // the same nodes for both meshes
  o.solver.kind = hhd::SolverKind::direct;
  return o;
}

TEST(StructuredPadding, ConformingAndTheSameDecompositionOnTrueCellsAsOneDelaunay) {
  const hhd::Input in = cloud(1500, 11);
  const hhd::Result s = hhd::decompose(in, padded_options(hhd::PaddingMesh::structured));
  const hhd::Result d = hhd::decompose(in, padded_options(hhd::PaddingMesh::delaunay));
  ASSERT_EQ(s.padding_mesh, "structured");
  ASSERT_EQ(d.padding_mesh, "delaunay");
  ASSERT_EQ(s.mesh.node_count(), d.mesh.node_count());
  EXPECT_EQ(mesh::count_nonconforming_facets(s.mesh), 0);
  EXPECT_EQ(mesh::count_nonconforming_facets(d.mesh), 0);
  // Both fill the padded box: the same total volume, and the same boundary nodes (the box faces).
  EXPECT_NEAR(s.hhd.volume.sum(), d.hhd.volume.sum(), 1e-12 * d.hhd.volume.sum());
  EXPECT_EQ(s.mesh.is_boundary, d.mesh.is_boundary);
  std::printf("structured: %ld cells (%ld Delaunay, %ld Kuhn, %ld flipped interface cubes); delaunay: %ld cells\n",
              static_cast<long>(s.mesh.cell_count()), static_cast<long>(s.padded_mesh_report.delaunay_cells),
              static_cast<long>(s.padded_mesh_report.structured_cells), static_cast<long>(s.padded_mesh_report.flipped_cubes),
              static_cast<long>(d.mesh.cell_count()));
  EXPECT_GT(s.padded_mesh_report.flipped_cubes, 0);  // the coned interface cubes are exercised

  // Both are Delaunay triangulations of the same nodes (they differ only in how co-spherical grid
  // cubes are split), so the true cells (no virtual node, generic positions) coincide.
  std::map<Key, Eigen::Index> true_cells_d;
  for (Eigen::Index t = 0; t < d.mesh.cell_count(); ++t)
    if (d.hhd.true_cell(t)) true_cells_d[cell_key(d.mesh, t)] = t;
  Eigen::Index matched = 0, true_s = 0;
  double num[3] = {0, 0, 0}, den[3] = {0, 0, 0};
  for (Eigen::Index t = 0; t < s.mesh.cell_count(); ++t) {
    if (!s.hhd.true_cell(t)) continue;
    ++true_s;
    const auto it = true_cells_d.find(cell_key(s.mesh, t));
    if (it == true_cells_d.end()) continue;
    ++matched;
    const Eigen::Index u = it->second;
    const Eigen::MatrixXd* fs[3] = {&s.hhd.grad_u, &s.hhd.curl_v, &s.hhd.harmonic};
    const Eigen::MatrixXd* fd[3] = {&d.hhd.grad_u, &d.hhd.curl_v, &d.hhd.harmonic};
    for (int p = 0; p < 3; ++p) {
      num[p] += s.hhd.volume(t) * (fs[p]->col(t) - fd[p]->col(u)).squaredNorm();
      den[p] += s.hhd.volume(t) * fd[p]->col(u).squaredNorm();
    }
  }
  EXPECT_EQ(true_s, static_cast<Eigen::Index>(true_cells_d.size()));
  EXPECT_EQ(matched, true_s);
  // The padding cells differ (Kuhn versus CGAL's tie-breaking of the grid cubes), which changes the
  // potentials slightly everywhere; on the true cells the parts agree to a few 1e-3 (measured
  // 2.0–2.4e-3 here); the tolerance is 1 %.
  const char* names[3] = {"grad_u", "curl_v", "h"};
  for (int p = 0; p < 3; ++p) {
    const double rel = std::sqrt(num[p] / den[p]);
    std::printf("true cells: relative L2 difference of %s %.2e\n", names[p], rel);
    EXPECT_LT(rel, 1e-2) << names[p];
  }
  // The structured padding keeps the exact orthogonality of grad u and curl v.
  EXPECT_LT(std::abs(s.hhd.diagnostics.cos_all.gradu_curlv), 1e-9);
}

TEST(StructuredPadding, JitterIsIgnoredSoTheStructuredMeshStillApplies) {
  const hhd::Input in = cloud(300, 3);
  hhd::Options o = padded_options(hhd::PaddingMesh::structured);
  o.virtual_nodes.jitter = 0.25;  // ignored: the structured mesh needs the exact grid
  const hhd::Result s = hhd::decompose(in, o);
  EXPECT_EQ(s.padding_mesh, "structured");
  EXPECT_EQ(mesh::count_nonconforming_facets(s.mesh), 0);
}

// The grid cubes' tetrahedra are translates of 42 reference cells (7 ways to split a cube × 6 tets):
// their P1 constants, computed once per pattern, must be those of every cell computed on its own.
TEST(StructuredPadding, PatternedGeometryEqualsEveryCellsOwn) {
  const hhd::Input in = cloud(400, 5);
  const hhd::Result s = hhd::decompose(in, padded_options(hhd::PaddingMesh::structured));
  ASSERT_EQ(s.padding_mesh, "structured");
  const mesh::SimplexMesh& m = s.mesh;
  ASSERT_EQ(m.first_patterned_cell + m.cell_pattern.size(), m.cell_count());
  EXPECT_GT(m.cell_pattern.size(), m.cell_count() / 2);
  EXPECT_LE(m.cell_pattern.maxCoeff(), 41);
  const hhd::P1Geometry patterned = hhd::p1_geometry(m), own = hhd::p1_geometry(m, false);
  EXPECT_EQ(patterned.grad.cols(), m.first_patterned_cell);  // no per-cell storage for the patterned cells
  EXPECT_EQ(own.grad.cols(), m.cell_count());
  const double scale = 1.0 / 0.001;  // |∇φ| ~ 1 / grid spacing
  double worst_grad = 0, worst_volume = 0;
  for (Eigen::Index t = 0; t < m.cell_count(); ++t) {
    for (int j = 0; j < 12; ++j) worst_grad = std::max(worst_grad, std::abs(patterned.gradients(t)[j] - own.gradients(t)[j]) / scale);
    worst_volume = std::max(worst_volume, std::abs(patterned.volume(t) - own.volume(t)) / own.volume(t));
  }
  EXPECT_LT(worst_grad, 1e-9);
  EXPECT_LT(worst_volume, 1e-9);
  const hhd::SparseMatrix a = hhd::stiffness(m, patterned), b = hhd::stiffness(m, own);
  EXPECT_LT((a - b).norm(), 1e-9 * b.norm());
  // The quality statistics weigh each pattern by its count: the same as measuring every cell.
  mesh::SimplexMesh plain = m;
  plain.cell_pattern.resize(0);
  const mesh::QualityStats qp = mesh::quality_stats(m), qc = mesh::quality_stats(plain);
  EXPECT_NEAR(qp.min_quality, qc.min_quality, 1e-9);
  EXPECT_NEAR(qp.median_quality, qc.median_quality, 1e-9);
  EXPECT_DOUBLE_EQ(qp.fraction_below_0_1, qc.fraction_below_0_1);
  EXPECT_DOUBLE_EQ(qp.fraction_below_0_01, qc.fraction_below_0_01);
  EXPECT_NEAR(qp.min_volume, qc.min_volume, 1e-9 * qc.min_volume);
  EXPECT_NEAR(qp.max_volume, qc.max_volume, 1e-9 * qc.max_volume);
  // Patterns that do not reach the last cell are a broken mesh, not silently wrong gradients.
  mesh::SimplexMesh broken = m;
  broken.first_patterned_cell -= 1;
  EXPECT_THROW(hhd::p1_geometry(broken), RuntimeFailure);
}

}  // namespace
}  // namespace gh::test
