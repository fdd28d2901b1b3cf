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
  const auto cells = gh::analysis::compute_cell_maps(s, gh::analysis::CellMapOptions::paper(kA));
  const auto m = gh::analysis::strain_maps(f, cells);
  int defined = 0;
  for (int i = 0; i < cells.grid.nx; ++i)
    for (int j = 0; j < cells.grid.ny; ++j) {
      if (!std::isfinite(m.volumetric(i, j))) continue;
      EXPECT_NEAR(m.volumetric(i, j), g.trace(), 1e-10);
      EXPECT_NEAR(m.shear(i, j), std::hypot(g(0, 0) - g(1, 1), g(0, 1) + g(1, 0)), 1e-10);
      ++defined;
    }
  EXPECT_GT(defined, 50);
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

TEST(StrainField, ASnapshotWithoutDisplacementsIsRefused) {
  gh::analysis::Snapshot s = displaced_lattice([](const Vec3&) { return Vec3::Zero(); });
  s.displacement.resize(3, 0);
  EXPECT_THROW(gh::analysis::delaunay_strain(s), gh::InputError);
}

}  // namespace
