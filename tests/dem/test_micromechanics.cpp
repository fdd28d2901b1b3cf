// Micromechanics (dem/micromechanics.hpp): the Love–Weber stress against two analytic contacts and
// against the walls' stress of a packing the engine brought to rest; the fabric of lattices.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/engine.hpp"
#include "dem/micromechanics.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

Engine lattice(int nx, int ny, int nz, double r, double spacing) {
  Vec3Array c(3, nx * ny * nz);
  int k = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < ny; ++j)
      for (int l = 0; l < nz; ++l) c.col(k++) = Vec3(i, j, l) * spacing;
  return Engine(make_spheres(c, Eigen::VectorXd::Constant(c.cols(), r), 2550.0), Material{}, {}, {.dt = 1e-7});
}

}  // namespace

TEST(Micromechanics, TwoSpheresGiveTheBranchVectorTimesTheForce) {
  // Radii 1 and 2 mm overlapping by U along x: f = K_n·U (eq. 3), the branch vector x_b − x_a.
  const double ra = 1e-3, rb = 2e-3, u = 1e-5;
  Vec3Array c(3, 2);
  c.col(0) = Vec3(0, 0, 0);
  c.col(1) = Vec3(ra + rb - u, 0, 0);
  Eigen::VectorXd r(2);
  r << ra, rb;
  const Material m;
  const Engine e(make_spheres(c, r, 2550.0), m, {}, {.dt = 1e-7});
  const auto contacts = e.contact_forces();
  ASSERT_EQ(contacts.size(), 1u);
  const double f = m.young * 2 * ra * rb / (ra + rb) * u;
  EXPECT_NEAR(contacts[0].force.x(), f, 1e-12 * f);
  const double volume = 1e-6;
  const Eigen::Matrix3d s = love_weber_stress(e.spheres().position, contacts, volume);
  EXPECT_NEAR(s(0, 0), f * (ra + rb - u) / volume, 1e-9 * f * (ra + rb) / volume);
  EXPECT_NEAR(s(1, 1), 0.0, 1e-12);
  EXPECT_NEAR(s(0, 1), 0.0, 1e-12);
  // Per sphere: each sphere's own arm (R − U/2) over its own volume.
  const auto per = sphere_stresses(e.spheres().position, e.spheres().radius, contacts);
  EXPECT_NEAR(per(0, 0), f * (ra - u / 2) / (4.0 / 3.0 * M_PI * ra * ra * ra), 1e-6 * per(0, 0));
  EXPECT_NEAR(per(0, 1), f * (rb - u / 2) / (4.0 / 3.0 * M_PI * rb * rb * rb), 1e-6 * per(0, 1));
}

TEST(Micromechanics, FabricOfLattices) {
  // A simple cubic lattice: as many contacts along each axis, F = I/3, no anisotropy.
  const double r = 1e-3;
  const Engine cubic = lattice(4, 4, 4, r, 2 * r - 1e-6);
  const auto contacts = cubic.contact_forces();
  EXPECT_EQ(contacts.size(), 3u * 48u);
  const Eigen::Matrix3d f = fabric_tensor(contacts);
  EXPECT_TRUE(f.isApprox(Eigen::Matrix3d::Identity() / 3.0, 1e-12)) << f;
  EXPECT_NEAR(fabric_anisotropy(f), 0.0, 1e-12);
  // A chain along x: F = e_x e_x, a = 15/2.
  const Engine chain = lattice(5, 1, 1, r, 2 * r - 1e-6);
  const Eigen::Matrix3d g = fabric_tensor(chain.contact_forces());
  EXPECT_NEAR(g(0, 0), 1.0, 1e-12);
  EXPECT_NEAR(g(1, 1) + g(2, 2), 0.0, 1e-12);
  EXPECT_NEAR(fabric_anisotropy(g), 7.5, 1e-12);
}

// 2D (normals in the x–y plane): a = a_1 − a_2 = 4·(F_1 − F_2) of φ(n) = (1 + a_ij n_i n_j)/2π.
TEST(Micromechanics, FabricOfALayer) {
  const double r = 1e-3;
  // A square lattice of discs: F = diag(1/2, 1/2, 0), no anisotropy in the plane (the 3D measure
  // would read the missing z contacts as 3.75).
  const Engine square = lattice(4, 4, 1, r, 2 * r - 1e-6);
  const Eigen::Matrix3d f = fabric_tensor(square.contact_forces());
  EXPECT_NEAR(f(2, 2), 0.0, 1e-15);
  EXPECT_NEAR(fabric_anisotropy(f, 2), 0.0, 1e-12);
  EXPECT_NEAR(fabric_anisotropy(f, 3), 3.75, 1e-12);
  // A chain: F = e_x e_x, a = 4.
  EXPECT_NEAR(fabric_anisotropy(fabric_tensor(lattice(5, 1, 1, r, 2 * r - 1e-6).contact_forces()), 2), 4.0, 1e-12);
  // Normals drawn from φ(θ) = (1 + A·cos 2θ)/2π (A = 0.6, by the inverse of its distribution
  // function (θ + (A/2)·sin 2θ)/π on [0, π)): the density's range of modulation a_1 − a_2 = 2A.
  const double amplitude = 0.6;
  const int m = 4000;
  std::vector<ContactForce> drawn(m);
  for (int k = 0; k < m; ++k) {
    const double u = (k + 0.5) / m;
    double theta = M_PI * u;
    for (int it = 0; it < 50; ++it)
      theta -= (theta + 0.5 * amplitude * std::sin(2 * theta) - M_PI * u) / (1 + amplitude * std::cos(2 * theta));
    drawn[static_cast<std::size_t>(k)].a = 0;
    drawn[static_cast<std::size_t>(k)].b = 1;
    drawn[static_cast<std::size_t>(k)].normal = Vec3(std::cos(theta), std::sin(theta), 0.0);
  }
  EXPECT_NEAR(fabric_anisotropy(fabric_tensor(drawn), 2), 2 * amplitude, 1e-5);
}

TEST(Micromechanics, LoveWeberAverageEqualsTheWallsStressAtRest) {
  // 343 spheres on a jittered lattice, six servo walls at a stress per axis; at rest the
  // volume average of the contact stresses is what the walls apply (docs/analysis.md).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jitter(-0.15e-3, 0.15e-3), radius(0.8e-3, 1.2e-3);
  const int n = 7;
  const double pitch = 2.5e-3;
  Vec3Array c(3, n * n * n);
  Eigen::VectorXd r(n * n * n);
  for (int k = 0; k < c.cols(); ++k) {
    c.col(k) = Vec3(k % n + 0.5, (k / n) % n + 0.5, k / (n * n) + 0.5) * pitch + Vec3(jitter(rng), jitter(rng), jitter(rng));
    r(k) = radius(rng);
  }
  const Material m;  // the paper's, with friction: the packing can hold an anisotropic stress at rest
  const double side = n * pitch;
  auto walls = box_walls(Box{Vec3::Zero(), Vec3::Constant(side)}, WallMaterial{});
  const Vec3 sigma(150e3, 200e3, 170e3);  // σ_x, σ_y, σ_z [Pa]
  Engine e(make_spheres(c, r, 2550.0), m, std::move(walls), {.dt = 0.0, .damping = 0.7});
  auto box = [&] {
    Vec3 len;
    for (int a = 0; a < 3; ++a) len[a] = e.walls()[2 * a + 1].position - e.walls()[2 * a].position;
    return len;
  };
  auto wall_stress = [&](int a) {  // the walls' own measure: the two walls' mean normal force over the face
    const Vec3 len = box();
    return 0.5 * (e.walls()[2 * a].normal_force + e.walls()[2 * a + 1].normal_force) / (len[(a + 1) % 3] * len[(a + 2) % 3]);
  };
  auto at_rest = [&] {
    for (int a = 0; a < 3; ++a)
      if (std::abs(wall_stress(a) - sigma[a]) > 0.005 * sigma[a]) return false;
    return e.unbalanced_force_ratio() < 1e-4;
  };
  for (int step = 0; step < 100000; ++step) {
    const Vec3 len = box();
    for (auto& w : e.walls()) {
      w.control = Wall::Control::Force;
      w.target_force = sigma[w.axis] * len[(w.axis + 1) % 3] * len[(w.axis + 2) % 3];
      w.max_speed = 0.2;
    }
    e.step();
    if (step % 1000 == 999 && at_rest()) break;
  }
  ASSERT_TRUE(at_rest()) << "unbalanced " << e.unbalanced_force_ratio() << " after " << e.step_count() << " steps";
  const Vec3 len = box();
  const double volume = len.prod();
  const Eigen::Matrix3d s = love_weber_stress(e.spheres().position, e.contact_forces(), volume);
  // The boundary's stress from what the engine recorded on the walls in the step loop (force and
  // moment about the origin; frictionless walls push along their axis only):
  // σ_ij = (1/V)·sym Σ_c x_c,i f_c,j over the walls' contacts, f on the wall.
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();  // t(b, a) = Σ x_b f_a
  for (const Wall& w : e.walls()) {
    const int a = w.axis;
    const Vec3& m = w.moment;
    t(a, a) += w.position * w.force[a];
    if (a == 0) t(1, 0) -= m.z(), t(2, 0) += m.y();
    if (a == 1) t(0, 1) += m.z(), t(2, 1) -= m.x();
    if (a == 2) t(1, 2) += m.x(), t(0, 2) -= m.y();
  }
  const Eigen::Matrix3d boundary = 0.5 * (t + t.transpose()) / volume;
  const double scale = sigma.mean();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) EXPECT_NEAR(s(i, j), boundary(i, j), 0.01 * scale) << "component " << i << j;
  // And its diagonal is the walls' normal stress.
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(s(a, a), wall_stress(a), 0.01 * wall_stress(a)) << "axis " << a;
}
