// The strain of the Delaunay cells (analysis/strain_field.hpp): a linear displacement field is
// reproduced exactly by every cell (P1 interpolation is exact for it), a rigid rotation has no
// strain, and a planted shear band shows its γ inside and nothing outside.
#include <gtest/gtest.h>

#include <random>

#include "analysis/strain_field.hpp"
#include "core/error.hpp"
#include "synthetic.hpp"

namespace {

using gh::Vec3;
using gh::analysis::testing::Lattice;

constexpr double kA = 2e-3;

// A simple cubic lattice 30 × 70 × 14 mm with every centre moved by up to 10 % of the spacing
// (so the Delaunay cells are not the lattice's degenerate ones), displaced by u(x).
template <class U>
gh::analysis::Snapshot displaced_lattice(U u) {
  const gh::Box box = gh::analysis::testing::make_box(Vec3::Zero(), Vec3(0.03, 0.07, 0.014));
  gh::analysis::Snapshot s = gh::analysis::testing::lattice_snapshot(Lattice::simple_cubic, kA, box);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> jitter(-0.1 * kA, 0.1 * kA);
  s.radius *= 0.8;  // no overlaps after the jitter
  s.displacement.resize(3, s.size());
  for (Eigen::Index p = 0; p < s.size(); ++p) {
    s.centre.col(p) += Vec3(jitter(rng), jitter(rng), jitter(rng));
    s.displacement.col(p) = u(Vec3(s.centre.col(p)));
  }
  return s;
}

Eigen::Matrix3d cell_strain(const gh::analysis::StrainField& f, Eigen::Index t) {
  return Eigen::Map<const Eigen::Matrix3d>(f.strain.col(t).data()).transpose();
}

// Every defined cell of the snapshot's strain maps shows εv = `volumetric` and γ = `shear`; returns
// how many cells are defined.
int expect_uniform_maps(const gh::analysis::Snapshot& s, const gh::analysis::StrainField& f, double volumetric, double shear) {
  const auto cells = gh::analysis::compute_cell_maps(s, gh::analysis::CellMapOptions::paper(kA));
  const auto m = gh::analysis::strain_maps(f, cells);
  int defined = 0;
  for (int i = 0; i < cells.grid.nx; ++i)
    for (int j = 0; j < cells.grid.ny; ++j) {
      if (!std::isfinite(m.volumetric(i, j))) continue;
      EXPECT_NEAR(m.volumetric(i, j), volumetric, 1e-10);
      EXPECT_NEAR(m.shear(i, j), shear, 1e-10);
      ++defined;
    }
  return defined;
}

TEST(StrainField, LinearDisplacementIsReproducedByEveryCell) {
  Eigen::Matrix3d g;
  g << -0.02, 0.013, 0.001,  //
      -0.004, 0.015, -0.002,  //
      0.003, 0.0005, 0.004;
  const gh::analysis::Snapshot s = displaced_lattice([&](const Vec3& x) { return Vec3(g * x + Vec3(1e-4, -2e-4, 3e-5)); });
  const auto f = gh::analysis::delaunay_strain(s);
  const Eigen::Matrix3d expected = 0.5 * (g + g.transpose());
  ASSERT_GT(f.mesh.cell_count(), 5 * s.size());
  double worst = 0;
  for (Eigen::Index t = 0; t < f.mesh.cell_count(); ++t) worst = std::max(worst, (cell_strain(f, t) - expected).norm());
  EXPECT_LT(worst, 1e-9);  // rounding, amplified by the flattest cells left after peeling
  // The maps: the same strain in every defined cell.
  EXPECT_GT(expect_uniform_maps(s, f, g.trace(), std::hypot(g(0, 0) - g(1, 1), g(0, 1) + g(1, 0))), 50);
}

TEST(StrainField, RigidRotationHasNoStrain) {
  const Vec3 omega(0.0, 0.0, 0.01);  // a small rotation about z, linearised: u = ω × x
  const auto f = gh::analysis::delaunay_strain(displaced_lattice([&](const Vec3& x) { return Vec3(omega.cross(x)); }));
  for (Eigen::Index t = 0; t < f.mesh.cell_count(); ++t) ASSERT_LT(cell_strain(f, t).norm(), 1e-11) << t;
}

// u_x = γ·(y − y0) inside a horizontal band of thickness h, constant beyond it.
TEST(StrainField, PlantedShearBandShowsItsShearInsideAndNoneOutside) {
  const double gamma = 0.05, y0 = 0.035, h = 0.03;
  const auto s = displaced_lattice([&](const Vec3& x) {
    return Vec3(gamma * std::clamp(x.y() - y0, -0.5 * h, 0.5 * h), 0.0, 0.0);
  });
  const auto f = gh::analysis::delaunay_strain(s);
  const auto cells = gh::analysis::compute_cell_maps(s, gh::analysis::CellMapOptions::paper(kA));
  const auto m = gh::analysis::strain_maps(f, cells);
  // The tetrahedra whose centroids fall in a cell's window (half-width a/2) reach at most about two
  // lattice spacings beyond it.
  const double reach = 0.5 * cells.cell_size + 2.5 * kA;
  int inside = 0, outside = 0;
  for (int i = 0; i < cells.grid.nx; ++i)
    for (int j = 0; j < cells.grid.ny; ++j) {
      if (!std::isfinite(m.shear(i, j))) continue;
      const double d = std::abs(cells.grid.y(j) - y0);
      // Simple shear keeps the volume; cells over the band's edges see the kink of u_x, which no
      // linear interpolation holds (their ε_xx is not 0), and are not checked.
      if (d < 0.5 * h - reach) {
        EXPECT_NEAR(m.shear(i, j), gamma, 1e-9) << j;
        EXPECT_NEAR(m.volumetric(i, j), 0.0, 1e-12);
        ++inside;
      } else if (d > 0.5 * h + reach) {
        EXPECT_NEAR(m.shear(i, j), 0.0, 1e-12) << j;
        EXPECT_NEAR(m.volumetric(i, j), 0.0, 1e-12);
        ++outside;
      }
    }
  EXPECT_GT(inside, 0);
  EXPECT_GT(outside, 0);
}

// 2D: a jittered square layer of discs (one layer of thickness t, '# dimension 2') displaced by an
// in-plane linear field: every Delaunay triangle carries exactly its ε (the in-plane block; nothing
// out of the plane), its volume is area × t, and the maps show the field's εv and γ everywhere;
// a rigid rotation about z has no strain.
gh::analysis::Snapshot displaced_layer(const Eigen::Matrix2d& g, double omega) {
  const double t = 0.8 * kA;
  gh::analysis::Snapshot s;
  s.dimension = 2;
  s.source = "synthetic layer";
  s.box = gh::analysis::testing::make_box(Vec3::Zero(), Vec3(0.03, 0.07, t));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.1 * kA, 0.1 * kA);
  std::vector<Vec3> centres;
  for (int i = 0; i < 15; ++i)
    for (int j = 0; j < 35; ++j) centres.push_back(Vec3((i + 0.5) * kA + jitter(rng), (j + 0.5) * kA + jitter(rng), 0.5 * t));
  const auto m = static_cast<Eigen::Index>(centres.size());
  s.id = Eigen::VectorXi::LinSpaced(m, 0, static_cast<int>(m) - 1);
  s.centre.resize(3, m);
  s.displacement.resize(3, m);
  for (Eigen::Index p = 0; p < m; ++p) {
    const Vec3 x = centres[static_cast<std::size_t>(p)];
    s.centre.col(p) = x;
    const Eigen::Vector2d u = g * x.head<2>() + omega * Eigen::Vector2d(-x.y(), x.x()) + Eigen::Vector2d(2e-5, -1e-5);
    s.displacement.col(p) = Vec3(u.x(), u.y(), 0.0);
  }
  s.radius = Eigen::VectorXd::Constant(m, 0.4 * kA);
  s.rotation = gh::Vec3Array::Zero(3, m);
  s.contacts = Eigen::VectorXi::Constant(m, 4);
  return s;
}

TEST(StrainField, TwoDimensionalLayerReproducesALinearFieldOnItsTriangles) {
  Eigen::Matrix2d g;
  g << -0.02, 0.013,  //
      -0.004, 0.015;
  const gh::analysis::Snapshot s = displaced_layer(g, 0.0);
  const auto f = gh::analysis::delaunay_strain(s);
  ASSERT_EQ(f.mesh.cells.rows(), 3);  // triangles
  ASSERT_GT(f.mesh.cell_count(), s.size());
  Eigen::Matrix3d expected = Eigen::Matrix3d::Zero();
  expected.topLeftCorner<2, 2>() = 0.5 * (g + g.transpose());
  double worst = 0, area = 0;
  for (Eigen::Index t = 0; t < f.mesh.cell_count(); ++t) worst = std::max(worst, (cell_strain(f, t) - expected).norm()), area += f.volume(t);
  EXPECT_LT(worst, 1e-9);
  // The triangles tile the centres' convex hull (up to the peeled slivers): area × t.
  EXPECT_NEAR(area / s.box.size().z(), 14 * kA * 34 * kA, 0.03 * 14 * kA * 34 * kA);
  EXPECT_GT(expect_uniform_maps(s, f, g.trace(), std::hypot(g(0, 0) - g(1, 1), g(0, 1) + g(1, 0))), 20);
  const auto rotated = gh::analysis::delaunay_strain(displaced_layer(Eigen::Matrix2d::Zero(), 0.01));
  for (Eigen::Index t = 0; t < rotated.mesh.cell_count(); ++t) ASSERT_LT(cell_strain(rotated, t).norm(), 1e-11) << t;
}

TEST(StrainField, ASnapshotWithoutDisplacementsIsRefused) {
  gh::analysis::Snapshot s = displaced_lattice([](const Vec3&) { return Vec3::Zero(); });
  s.displacement.resize(3, 0);
  EXPECT_THROW(gh::analysis::delaunay_strain(s), gh::InputError);
}

}  // namespace
