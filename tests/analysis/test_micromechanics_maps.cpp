// The per-cell micromechanics (analysis/micromechanics.hpp) on a simple cubic lattice whose contacts
// carry known forces: the Love–Weber stress of a cell is the force per lattice face, σ_kk = F_k/a²,
// in every cell (a cell of 5 lattice spacings holds 125 centres wherever it lies), and the fabric
// of contacts along chosen axes has a closed form. The strong network keeps exactly the contacts
// above the mean normal force.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <tuple>

#include "analysis/cell_maps.hpp"
#include "analysis/micromechanics.hpp"
#include "synthetic.hpp"

namespace {

using gh::Vec3;
using gh::analysis::testing::Lattice;

constexpr double kA = 2e-3;  // lattice constant = the spheres' diameter [m]

struct LatticeCase {
  gh::analysis::Snapshot snap;
  std::vector<gh::dem::ContactForce> contacts;
  long along[3] = {0, 0, 0};  // contacts per axis
};

// Every touching pair along the axes whose force is given (a force ≤ 0: that axis has no contacts);
// the force on the upper sphere b is F·e_k (compression), at the middle of the pair.
LatticeCase lattice_with_forces(const Vec3& force) {
  LatticeCase c;
  const gh::Box box = gh::analysis::testing::make_box(Vec3::Zero(), Vec3(20 * kA, 20 * kA, 11 * kA));
  c.snap = gh::analysis::testing::lattice_snapshot(Lattice::simple_cubic, kA, box);
  std::map<std::tuple<long, long, long>, std::int32_t> at;
  auto key = [&](const Vec3& p) {
    const Eigen::Vector3d q = (p - box.lo) / kA - Vec3::Constant(0.5);
    return std::tuple<long, long, long>{std::lround(q.x()), std::lround(q.y()), std::lround(q.z())};
  };
  for (Eigen::Index p = 0; p < c.snap.size(); ++p) at[key(c.snap.centre.col(p))] = static_cast<std::int32_t>(p);
  for (const auto& [k, a] : at)
    for (int axis = 0; axis < 3; ++axis) {
      if (!(force(axis) > 0)) continue;
      auto n = k;
      ++(axis == 0 ? std::get<0>(n) : axis == 1 ? std::get<1>(n) : std::get<2>(n));
      const auto b = at.find(n);
      if (b == at.end()) continue;
      gh::dem::ContactForce f;
      f.a = a;
      f.b = b->second;
      f.normal = Vec3::Unit(axis);
      f.force = force(axis) * f.normal;
      f.point = 0.5 * (c.snap.centre.col(a) + c.snap.centre.col(b->second));
      c.contacts.push_back(f);
      ++c.along[axis];
    }
  return c;
}

gh::analysis::CellMaps paper_cells(const gh::analysis::Snapshot& snap) {
  return gh::analysis::compute_cell_maps(snap, gh::analysis::CellMapOptions::paper(kA));  // 5a × 5a × 5a, step a
}

TEST(MicromechanicsMaps, StressOfEveryInteriorCellIsTheForcePerLatticeFace) {
  const LatticeCase c = lattice_with_forces(Vec3(1.0, 3.0, 2.0));
  const auto cells = paper_cells(c.snap);
  const auto m = gh::analysis::micromechanics_maps(c.snap, c.contacts, cells);
  const double face = kA * kA;
  int checked = 0;
  // Cells 1 … n−2: all their spheres have both neighbours along x and y; the slice is inside in z.
  for (int i = 1; i + 1 < cells.grid.nx; ++i)
    for (int j = 1; j + 1 < cells.grid.ny; ++j) {
      if (!std::isfinite(cells.coordination(i, j))) continue;
      EXPECT_NEAR(m.mean_stress(i, j), 2.0 / face, 1e-9 / face) << i << "," << j;            // (1 + 3 + 2)/3
      EXPECT_NEAR(m.deviator_stress(i, j), std::sqrt(3.0) / face, 1e-9 / face) << i << "," << j;  // sqrt(((1−3)² + 1 + 1)/2)
      EXPECT_NEAR(m.stress_direction(i, j), M_PI / 2, 1e-12);  // σ_yy is the major stress
      EXPECT_NEAR(m.fabric_anisotropy(i, j), 0.0, 1e-12);      // contacts along all three axes: F = I/3
      ++checked;
    }
  EXPECT_GT(checked, 100);
  // Cells the coordination map leaves undefined stay undefined.
  for (int i = 0; i < cells.grid.nx; ++i)
    for (int j = 0; j < cells.grid.ny; ++j)
      EXPECT_EQ(std::isfinite(m.mean_stress(i, j)), std::isfinite(cells.coordination(i, j)));
}

TEST(MicromechanicsMaps, FabricOfContactsAlongChosenAxes) {
  // x and y contacts only: F = diag(1/2, 1/2, 0), F' = diag(1/6, 1/6, −1/3), a = 7.5·(1/6 + 1/3).
  {
    const LatticeCase c = lattice_with_forces(Vec3(1.0, 1.0, 0.0));
    const auto cells = paper_cells(c.snap);
    const auto m = gh::analysis::micromechanics_maps(c.snap, c.contacts, cells);
    const int i = cells.grid.nx / 2, j = cells.grid.ny / 2;
    ASSERT_TRUE(std::isfinite(cells.coordination(i, j)));
    EXPECT_NEAR(m.fabric_anisotropy(i, j), 3.75, 1e-12);
  }
  // Vertical chains: F = diag(0, 1, 0), a = 7.5, the major direction vertical.
  {
    const LatticeCase c = lattice_with_forces(Vec3(0.0, 1.0, 0.0));
    const auto cells = paper_cells(c.snap);
    const auto m = gh::analysis::micromechanics_maps(c.snap, c.contacts, cells);
    const int i = cells.grid.nx / 2, j = cells.grid.ny / 2;
    EXPECT_NEAR(m.fabric_anisotropy(i, j), 7.5, 1e-12);
    EXPECT_NEAR(m.fabric_direction(i, j), M_PI / 2, 1e-12);
    EXPECT_NEAR(m.stress_direction(i, j), M_PI / 2, 1e-12);
  }
}

// 2D: a square lattice of touching discs (spacing a) in one layer of thickness t whose x and y
// contacts carry F_x and F_y. Each disc's two x contacts give a·F_x, so a cell of 5a × 5a holding 25
// centres has σ_xx = F_x/(a·t), σ_yy = F_y/(a·t); p and q are the in-plane ones, (σ_xx + σ_yy)/2 and
// |σ_yy − σ_xx|; the fabric anisotropy 4·(F_1 − F_2) is 0 with both axes, 4 with vertical chains.
LatticeCase layer_with_forces(double fx, double fy, double t) {
  LatticeCase c;
  gh::analysis::Snapshot& s = c.snap;
  s.dimension = 2;
  s.source = "layer";
  s.box = gh::analysis::testing::make_box(Vec3::Zero(), Vec3(20 * kA, 20 * kA, t));
  const int n = 22;  // rows and columns -1 … 20: the box filled right up to its edges
  auto index = [&](int i, int j) { return static_cast<std::int32_t>((i + 1) * n + (j + 1)); };
  s.centre.resize(3, n * n);
  for (int i = -1; i + 1 < n; ++i)
    for (int j = -1; j + 1 < n; ++j) s.centre.col(index(i, j)) = Vec3((i + 0.5) * kA, (j + 0.5) * kA, 0.5 * t);
  s.id = Eigen::VectorXi::LinSpaced(n * n, 0, n * n - 1);
  s.radius = Eigen::VectorXd::Constant(n * n, 0.5 * kA);
  s.rotation = gh::Vec3Array::Zero(3, n * n);
  s.contacts = Eigen::VectorXi::Constant(n * n, 4);
  for (int i = -1; i + 1 < n; ++i)
    for (int j = -1; j + 1 < n; ++j)
      for (int axis = 0; axis < 2; ++axis) {
        const double f = axis == 0 ? fx : fy;
        const int i2 = i + (axis == 0), j2 = j + (axis == 1);
        if (!(f > 0) || i2 + 1 >= n || j2 + 1 >= n) continue;
        gh::dem::ContactForce k;
        k.a = index(i, j);
        k.b = index(i2, j2);
        k.normal = Vec3::Unit(axis);
        k.force = f * k.normal;
        k.point = 0.5 * (s.centre.col(k.a) + s.centre.col(k.b));
        c.contacts.push_back(k);
        ++c.along[axis];
      }
  return c;
}

TEST(MicromechanicsMaps, LayerOfDiscsHasTheInPlaneStressAndFabric) {
  const double t = 0.7 * kA;
  {
    const LatticeCase c = layer_with_forces(1.0, 3.0, t);
    const auto cells = paper_cells(c.snap);
    const auto m = gh::analysis::micromechanics_maps(c.snap, c.contacts, cells);
    const double unit = 1.0 / (kA * t);
    int checked = 0;
    for (int i = 1; i + 1 < cells.grid.nx; ++i)
      for (int j = 1; j + 1 < cells.grid.ny; ++j) {
        ASSERT_TRUE(std::isfinite(cells.coordination(i, j))) << i << "," << j;
        EXPECT_NEAR(m.mean_stress(i, j), 2.0 * unit, 1e-9 * unit) << i << "," << j;     // (1 + 3)/2
        EXPECT_NEAR(m.deviator_stress(i, j), 2.0 * unit, 1e-9 * unit) << i << "," << j;  // 3 − 1
        EXPECT_NEAR(m.stress_direction(i, j), M_PI / 2, 1e-12);
        EXPECT_NEAR(m.fabric_anisotropy(i, j), 0.0, 1e-12);
        ++checked;
      }
    EXPECT_GT(checked, 100);
    // Over the whole box: the same fabric, the anisotropy of the circle (not 3.75 of a sphere's).
    const auto whole = gh::analysis::micromechanics(c.snap, gh::io::ContactTable{}, c.contacts);
    EXPECT_NEAR(whole.anisotropy, 4.0 * std::abs(double(c.along[0] - c.along[1])) / double(c.along[0] + c.along[1]), 1e-12);
  }
  {
    const LatticeCase c = layer_with_forces(0.0, 2.0, t);
    const auto cells = paper_cells(c.snap);
    const auto m = gh::analysis::micromechanics_maps(c.snap, c.contacts, cells);
    const int i = cells.grid.nx / 2, j = cells.grid.ny / 2;
    EXPECT_NEAR(m.fabric_anisotropy(i, j), 4.0, 1e-12);
    EXPECT_NEAR(m.fabric_direction(i, j), M_PI / 2, 1e-12);
    EXPECT_NEAR(m.mean_stress(i, j), 1.0 / (kA * t), 1e-9 / (kA * t));
    EXPECT_NEAR(m.deviator_stress(i, j), 2.0 / (kA * t), 1e-9 / (kA * t));
  }
}

TEST(MicromechanicsMaps, InPlaneDirectionOfARotatedTensor) {
  for (const double theta : {-1.5, -0.7, 0.0, 0.3, 1.2, M_PI / 2}) {
    const Eigen::Matrix3d r = Eigen::AngleAxisd(theta, Vec3::UnitZ()).toRotationMatrix();
    const Eigen::Matrix3d t = r * Eigen::Vector3d(3.0, 1.0, 2.0).asDiagonal() * r.transpose();  // major along x, turned by θ
    EXPECT_NEAR(gh::analysis::in_plane_direction(t), theta, 1e-12) << theta;
  }
  // The range is (−π/2, π/2]: −π/2 is reported as +π/2.
  EXPECT_NEAR(gh::analysis::in_plane_direction(Eigen::Vector3d(1.0, 3.0, 2.0).asDiagonal()), M_PI / 2, 1e-15);
}

TEST(MicromechanicsMaps, StrongNetworkIsTheContactsAboveTheMeanForce) {
  const LatticeCase c = lattice_with_forces(Vec3(1.0, 4.0, 1.5));
  const double total = static_cast<double>(c.along[0] + c.along[1] + c.along[2]);
  const double mean = (1.0 * c.along[0] + 4.0 * c.along[1] + 1.5 * c.along[2]) / total;
  ASSERT_LT(mean, 4.0);
  ASSERT_GT(mean, 1.5);
  const auto net = gh::analysis::strong_force_network(c.snap, c.contacts);
  EXPECT_EQ(net.sphere_contacts, static_cast<std::size_t>(total));
  EXPECT_NEAR(net.mean_normal_force, mean, 1e-12);
  ASSERT_EQ(net.from.cols(), c.along[1]);  // exactly the vertical contacts
  for (Eigen::Index k = 0; k < net.from.cols(); ++k) {
    EXPECT_EQ(net.normal_force(k), 4.0);
    EXPECT_NEAR((net.to.col(k) - net.from.col(k) - Vec3(0, kA, 0)).norm(), 0.0, 1e-15);
  }
  // Wall contacts (b < 0) are not part of it.
  auto with_wall = c.contacts;
  gh::dem::ContactForce wall;
  wall.a = 0;
  wall.b = -1;
  wall.normal = Vec3::UnitY();
  wall.force = 100.0 * wall.normal;
  with_wall.push_back(wall);
  EXPECT_EQ(gh::analysis::strong_force_network(c.snap, with_wall).from.cols(), c.along[1]);
}

}  // namespace
