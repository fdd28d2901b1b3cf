// Cell maps: exact void ratio on lattices of known porosity, rotation averages, coordination numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/cell_maps.hpp"
#include "core/error.hpp"
#include "synthetic.hpp"

using namespace gh::analysis;
using namespace gh::analysis::testing;
using gh::Vec3;

namespace {

constexpr double kPi = std::numbers::pi;
const double d50 = 2.5e-3;

// Every defined cell must hold `expected`; returns how many cells there are.
int expect_uniform(const Eigen::ArrayXXd& v, double expected, double tol) {
  int cells = 0;
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    EXPECT_TRUE(std::isfinite(v.data()[k]));
    EXPECT_NEAR(v.data()[k], expected, tol) << "cell " << k;
    ++cells;
  }
  return cells;
}

}  // namespace

// Porosity of a lattice filling whole unit cells: the cell edge and the step are multiples of the
// lattice constant, so every averaging cell holds whole periods of the lattice, wherever it sits.
struct LatticeCase {
  Lattice kind;
  double expected_void_ratio;
};

class LatticeVoidRatio : public ::testing::TestWithParam<LatticeCase> {};

TEST_P(LatticeVoidRatio, IsExactInEveryCell) {
  const auto [kind, expected] = GetParam();
  const double a = d50;  // lattice constant
  const auto box = make_box(Vec3(0, 0, 0), Vec3(16 * a, 24 * a, 12 * a));
  const Snapshot s = lattice_snapshot(kind, a, box);
  const CellMaps m = compute_cell_maps(s, CellMapOptions::paper(d50));
  EXPECT_EQ(m.grid.nx, 12);  // (16 - 5) / 1 + 1
  EXPECT_EQ(m.grid.ny, 20);
  EXPECT_NEAR(m.slice_z1 - m.slice_z0, 5 * d50, 1e-15);
  EXPECT_NEAR(0.5 * (m.slice_z0 + m.slice_z1), 6 * a, 1e-15);
  EXPECT_EQ(expect_uniform(m.void_ratio, expected, 1e-6), 12 * 20);
}

INSTANTIATE_TEST_SUITE_P(KnownPorosity, LatticeVoidRatio,
                         ::testing::Values(LatticeCase{Lattice::simple_cubic, 6.0 / kPi - 1.0},
                                           LatticeCase{Lattice::body_centred, 8.0 / (kPi * std::sqrt(3.0)) - 1.0},
                                           LatticeCase{Lattice::face_centred, 3.0 * std::sqrt(2.0) / kPi - 1.0}));

TEST(CellMaps, SimpleCubicAtAnOddOffsetStaysExactForWholePeriods) {
  // Slice centre and box origin off the lattice planes: cells still span whole periods.
  const double a = d50;
  const auto box = make_box(Vec3(0.013, -0.4, 0.2), Vec3(0.013 + 10 * a, -0.4 + 14 * a, 0.2 + 9 * a));
  const Snapshot s = lattice_snapshot(Lattice::simple_cubic, a, box);
  CellMapOptions o = CellMapOptions::paper(d50);
  o.slice_centre = 0.2 + 4.37 * a;
  const CellMaps m = compute_cell_maps(s, o);
  EXPECT_EQ(expect_uniform(m.void_ratio, 6.0 / kPi - 1.0, 1e-6), 6 * 10);
}

TEST(CellMaps, NonCommensurateCellSeesThePartialSpheres) {
  // One sphere of radius R at the centre of a cell of edge 3R: e = 27R³/(4/3 π R³) - 1, and cutting
  // the cell through the sphere's centre (cell edge 3R but sphere on a face) halves the solid.
  const double R = 1e-3;
  gh::analysis::Snapshot s;
  s.source = "one sphere";
  s.box = make_box(Vec3(0, 0, 0), Vec3(3 * R, 3 * R, 3 * R));
  s.centre = Vec3(1.5 * R, 1.5 * R, 1.5 * R);
  s.radius = Eigen::VectorXd::Constant(1, R);
  s.rotation = gh::Vec3Array::Zero(3, 1);
  s.contacts = Eigen::VectorXi::Constant(1, 3);
  s.id = Eigen::VectorXi::Zero(1);
  const CellMapOptions o{3 * R, R, 3 * R, std::nullopt, false};  // the cell is larger than the "specimen"
  const CellMaps m = compute_cell_maps(s, o);
  ASSERT_EQ(m.grid.nx, 1);
  EXPECT_NEAR(m.void_ratio(0, 0), 27.0 / (4.0 / 3.0 * kPi) - 1.0, 1e-12);
  s.centre(0, 0) = 0.0;  // centre on the cell's face x = 0: half the sphere inside
  EXPECT_NEAR(compute_cell_maps(s, o).void_ratio(0, 0), 27.0 / (2.0 / 3.0 * kPi) - 1.0, 1e-12);
}

TEST(CellMaps, RigidlyRotatedPackingShowsTheImposedAngle) {
  const double a = d50;
  const auto box = make_box(Vec3(0, 0, 0), Vec3(12 * a, 16 * a, 10 * a));
  Snapshot s = lattice_snapshot(Lattice::face_centred, a, box);
  const double angle = 37.5 * kPi / 180.0;
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (Eigen::Index p = 0; p < s.size(); ++p) {
    const Vec3 axis = Vec3(g(rng), g(rng), g(rng)).normalized();  // any axis: ω is the resultant angle
    s.rotation.col(p) = angle * axis;
  }
  const CellMaps m = compute_cell_maps(s, CellMapOptions::paper(d50));
  expect_uniform(m.rotation, angle, 1e-12);
}

TEST(CellMaps, RotationIsVolumeWeighted) {
  // Two equal spheres in one cell: one fully inside with ω1, one cut in half by a face with ω2.
  const double R = 1e-3;
  Snapshot s;
  s.source = "two spheres";
  s.box = make_box(Vec3(0, 0, 0), Vec3(6 * R, 6 * R, 6 * R));
  s.centre.resize(3, 2);
  s.centre.col(0) = Vec3(3 * R, 3 * R, 3 * R);
  s.centre.col(1) = Vec3(6 * R, 3 * R, 3 * R);  // on the face x = 6R
  s.radius = Eigen::VectorXd::Constant(2, 0.9 * R);
  s.rotation = gh::Vec3Array::Zero(3, 2);
  s.rotation(2, 0) = 0.1;
  s.rotation(0, 1) = -0.4;  // |rot| = 0.4
  s.contacts = Eigen::VectorXi::Constant(2, 1);
  s.id = Eigen::VectorXi::LinSpaced(2, 0, 1);
  const CellMaps m = compute_cell_maps(s, {6 * R, R, 6 * R, std::nullopt, false});
  ASSERT_EQ(m.grid.nx, 1);
  EXPECT_NEAR(m.rotation(0, 0), (0.1 * 1.0 + 0.4 * 0.5) / 1.5, 1e-12);
}

// A specimen whose upper-left block is gone (as when a block slides away behind a membrane), in a
// box that still spans the whole: the cells reaching into the empty part are undefined, every other
// cell keeps the lattice's exact void ratio; without clipping the former read far more void.
TEST(CellMaps, CellsOutsideTheGrainsEnvelopeAreUndefined) {
  const double a = d50;
  const auto box = make_box(Vec3(0, 0, 0), Vec3(16 * a, 24 * a, 10 * a));
  const Snapshot full = lattice_snapshot(Lattice::simple_cubic, a, box);
  std::vector<Eigen::Index> keep;
  for (Eigen::Index p = 0; p < full.size(); ++p)
    if (!(full.centre(0, p) < 4 * a && full.centre(1, p) > 12 * a)) keep.push_back(p);
  Snapshot s = full;
  s.centre = full.centre(Eigen::all, keep);
  s.radius = full.radius(keep);
  s.rotation = full.rotation(Eigen::all, keep);
  s.contacts = full.contacts(keep);
  s.id = full.id(keep);
  const CellMaps m = compute_cell_maps(s, CellMapOptions::paper(d50));
  int outside = 0, exact = 0;
  for (int i = 0; i < m.grid.nx; ++i)
    for (int j = 0; j < m.grid.ny; ++j) {
      const double x0 = m.grid.x(i) - 2.5 * a, y1 = m.grid.y(j) + 2.5 * a;
      if (x0 < 4 * a - 0.5 * a && y1 > 12 * a + 0.5 * a) {
        EXPECT_TRUE(std::isnan(m.void_ratio(i, j))) << i << "," << j;
        EXPECT_TRUE(std::isnan(m.rotation(i, j))) << i << "," << j;
        ++outside;
      } else if (x0 >= 4 * a || y1 <= 12 * a) {
        EXPECT_NEAR(m.void_ratio(i, j), 6.0 / kPi - 1.0, 1e-6) << i << "," << j;
        ++exact;
      }
    }
  EXPECT_EQ(m.cells_outside, outside);
  EXPECT_GT(outside, 20);
  EXPECT_GT(exact, 100);
  CellMapOptions all = CellMapOptions::paper(d50);
  all.clip_to_material = false;
  const CellMaps unclipped = compute_cell_maps(s, all);
  EXPECT_EQ(unclipped.cells_outside, 0);
  EXPECT_GT(unclipped.void_ratio(0, m.grid.ny - 1), 1.5 * (6.0 / kPi - 1.0));
}

// Behind a membrane the box holds the faces' mean positions and grains bulge out of it: the grid
// follows them when they reach more than a largest diameter beyond the box, not for less.
TEST(CellMaps, GridReachesGrainsBulgingOutOfTheBox) {
  // Simple cubic, radius a/2; the lattice helper fills [-a, 17a] in x (centres up to a radius
  // beyond the box it is given).
  const double a = d50;
  Snapshot s = lattice_snapshot(Lattice::simple_cubic, a, make_box(Vec3(0, 0, 0), Vec3(16 * a, 12 * a, 10 * a)));
  s.box.lo.x() = 4 * a;  // the grains stick out of it by 5a > 2·(a/2): the grid starts at -a
  CellMaps m = compute_cell_maps(s, CellMapOptions::paper(d50));
  EXPECT_EQ(m.grid.nx, 13);  // [-a, 16a]: (17 - 5) / 1 + 1
  EXPECT_NEAR(m.grid.x(0), 1.5 * a, 1e-12);
  EXPECT_EQ(expect_uniform(m.void_ratio, 6.0 / kPi - 1.0, 1e-6), 13 * 8);
  s.box.lo.x() = -0.5 * a;  // out by half a diameter only: the box rules
  m = compute_cell_maps(s, CellMapOptions::paper(d50));
  EXPECT_EQ(m.grid.nx, 12);  // [-a/2, 16a], centred: first cell from -a/4
  EXPECT_NEAR(m.grid.x(0), 2.25 * a, 1e-12);
}

TEST(Coordination, CountsRattlersAsSpheresWithFewerThanTwoContacts) {
  Eigen::VectorXi c(10);
  c << 6, 6, 6, 6, 1, 0, 4, 4, 2, 5;
  const Coordination z = coordination(c);
  EXPECT_EQ(z.spheres, 10);
  EXPECT_EQ(z.rattlers, 2);
  EXPECT_DOUBLE_EQ(z.mean, 40.0 / 10.0);
  EXPECT_DOUBLE_EQ(z.mean_no_rattlers, 39.0 / 8.0);
}

TEST(CellMaps, CoordinationPerCellCountsSpheresByCentre) {
  // Simple cubic lattice; spheres left of x = 8a have 6 contacts, the others alternate 1 (rattler)
  // and 3 along y. Cells wholly on the left read 6; cells wholly on the right read 2 with rattlers
  // (whole periods in y hold as many of each) and 3 without.
  const double a = d50;
  const auto box = make_box(Vec3(0, 0, 0), Vec3(16 * a, 20 * a, 10 * a));
  Snapshot s = lattice_snapshot(Lattice::simple_cubic, a, box);
  for (Eigen::Index p = 0; p < s.size(); ++p) {
    const int row = static_cast<int>(std::floor(s.centre(1, p) / a));
    s.contacts(p) = s.centre(0, p) < 8 * a ? 6 : (row % 2 ? 1 : 3);
  }
  const CellMapOptions o{4 * a, a, 5 * a, std::nullopt};  // 4 rows per cell: 2 of each kind
  const CellMaps m = compute_cell_maps(s, o);
  for (int i = 0; i < m.grid.nx; ++i)
    for (int j = 0; j < m.grid.ny; ++j) {
      const double x_lo = m.grid.x(i) - 2 * a, x_hi = m.grid.x(i) + 2 * a;
      if (x_hi <= 8 * a) {
        EXPECT_DOUBLE_EQ(m.coordination(i, j), 6.0);
        EXPECT_DOUBLE_EQ(m.coordination_no_rattlers(i, j), 6.0);
      } else if (x_lo >= 8 * a) {
        EXPECT_DOUBLE_EQ(m.coordination(i, j), 2.0);
        EXPECT_DOUBLE_EQ(m.coordination_no_rattlers(i, j), 3.0);
      }
    }
}

TEST(CellMaps, RejectsImpossibleGeometry) {
  const auto box = make_box(Vec3(0, 0, 0), Vec3(0.01, 0.01, 0.01));
  const Snapshot s = lattice_snapshot(Lattice::simple_cubic, 1e-3, box);
  EXPECT_THROW(compute_cell_maps(s, {0.02, 1e-3, 5e-3, std::nullopt}), gh::InputError);  // cell > box
  EXPECT_THROW(compute_cell_maps(s, {5e-3, 1e-3, 0.02, std::nullopt}), gh::InputError);  // slice > box
  EXPECT_THROW(compute_cell_maps(s, {5e-3, 0.0, 5e-3, std::nullopt}), gh::InputError);
}

// 2D: a square lattice of touching discs (constant a, radius a/2) in one layer of thickness t: the
// area fraction is π/4 in any cell spanning whole periods, so e = 4/π − 1 in every cell, at any
// offset, and the slice is the whole layer (whatever the 3D slice options say).
TEST(CellMaps, SquareLatticeOfDiscsHasTheTwoDimensionalVoidRatioInEveryCell) {
  const double a = d50, t = 0.7 * d50;
  for (double offset : {0.0, 0.37 * a}) {
    Snapshot s;
    s.dimension = 2;
    s.box = make_box(Vec3(offset, offset, 0), Vec3(offset + 16 * a, offset + 24 * a, t));
    std::vector<Vec3> centres;
    for (int i = -1; i <= 16; ++i)
      for (int j = -1; j <= 24; ++j) centres.push_back(Vec3(offset + (i + 0.5) * a, offset + (j + 0.5) * a, 0.5 * t));
    const auto m = static_cast<Eigen::Index>(centres.size());
    s.id = Eigen::VectorXi::LinSpaced(m, 0, static_cast<int>(m) - 1);
    s.centre.resize(3, m);
    for (Eigen::Index p = 0; p < m; ++p) s.centre.col(p) = centres[static_cast<std::size_t>(p)];
    s.radius = Eigen::VectorXd::Constant(m, 0.5 * a);
    s.rotation = gh::Vec3Array::Zero(3, m);
    s.rotation.row(2).setConstant(0.1);
    s.contacts = Eigen::VectorXi::Constant(m, 4);
    CellMapOptions o = CellMapOptions::paper(d50);
    o.cell_step = 0.5 * a;  // cells at half-period offsets too
    o.clip_to_material = false;
    const CellMaps maps = compute_cell_maps(s, o);
    EXPECT_NEAR(maps.slice_z1 - maps.slice_z0, t, 1e-15);
    EXPECT_GT(expect_uniform(maps.void_ratio, 4.0 / kPi - 1.0, 1e-12), 100);
    expect_uniform(maps.rotation, 0.1, 1e-12);
  }
}
