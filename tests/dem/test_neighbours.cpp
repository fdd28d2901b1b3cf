// The cell-grid candidate search against brute force, and history surviving rebuilds.
#include <gtest/gtest.h>

#include <random>

#include "dem/engine.hpp"
#include "dem/neighbours.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

// Random polydisperse cloud (radii 1:3, like the paper's grading) with overlaps allowed.
void random_cloud(int n, unsigned seed, Vec3Array& x, Eigen::VectorXd& r) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  x.resize(3, n);
  r.resize(n);
  for (int i = 0; i < n; ++i) {
    x.col(i) = Vec3(u(rng) * 0.02, u(rng) * 0.05, u(rng) * 0.01);
    r[i] = 0.000625 + u(rng) * 0.00125;
  }
}

}  // namespace

TEST(Neighbours, CellSearchFindsExactlyTheBruteForcePairs) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Vec3Array x;
    Eigen::VectorXd r;
    random_cloud(3000, seed, x, r);
    for (double margin : {0.0, 1e-4, 2e-3}) {
      std::vector<SpherePair> brute;
      for (int a = 0; a < x.cols(); ++a)
        for (int b = a + 1; b < x.cols(); ++b)
          if ((x.col(a) - x.col(b)).norm() < r[a] + r[b] + margin) brute.push_back({a, b});
      const auto found = find_sphere_pairs(x, r, margin);
      ASSERT_EQ(found.size(), brute.size()) << "seed " << seed << " margin " << margin;
      EXPECT_TRUE(std::equal(found.begin(), found.end(), brute.begin()));
    }
  }
}

TEST(Neighbours, WallPairsWithinMargin) {
  Vec3Array x;
  Eigen::VectorXd r;
  random_cloud(2000, 7, x, r);
  Box box;
  box.lo = Vec3(0.001, 0.002, 0.001);
  box.hi = Vec3(0.019, 0.048, 0.009);
  const auto walls = box_walls(box, WallMaterial{});
  const double margin = 3e-4;
  const auto found = find_wall_pairs(x, r, walls, margin);
  std::size_t expected = 0;
  for (const auto& w : walls)
    for (int i = 0; i < x.cols(); ++i)
      if (w.side * (x(w.axis, i) - w.position) - r[i] < margin) ++expected;
  EXPECT_EQ(found.size(), expected);
  EXPECT_TRUE(std::is_sorted(found.begin(), found.end()));
}

// A sphere resting on a wall off the origin: the wall receives the sphere's weight and its moment
// about the origin, x_contact × F.
TEST(Walls, RecordForceAndMomentReceived) {
  Vec3Array x(3, 1);
  const double r = 1e-3;
  x.col(0) = Vec3(0.01, r, 0.02);
  Spheres s = make_spheres(x, Eigen::VectorXd::Constant(1, r), 2550.0);
  Box box;
  box.lo = Vec3(-1, 0, -1);
  box.hi = Vec3(1, 1, 1);
  EngineParams p;
  p.threads = 1;
  p.damping = 0.7;
  p.gravity = Vec3(0, -9.81, 0);
  Engine e(s, Material{}, {box_walls(box, WallMaterial{})[2]}, p);  // the floor y = 0
  e.run(20000);
  const double weight = s.mass[0] * 9.81;
  const Wall& floor = e.walls()[0];
  EXPECT_NEAR(floor.force.y(), -weight, 1e-6 * weight);  // pushed down by the sphere
  EXPECT_NEAR(floor.normal_force, weight, 1e-6 * weight);
  const Vec3 contact(0.01, 0.0, 0.02);
  const Vec3 expected = contact.cross(Vec3(0, -weight, 0));
  EXPECT_LT((floor.moment - expected).norm(), 1e-3 * expected.norm());
}

// Sliding a loaded contact far enough to force many list rebuilds must not lose its history:
// the shear force keeps growing as K_s·(tangential displacement) up to the Coulomb limit.
TEST(Neighbours, ContactHistorySurvivesRebuilds) {
  Material mat;
  mat.friction_angle = std::atan(100.0);
  Vec3Array x(3, 3);
  const double r = 1e-3, overlap = 1e-6;
  x.col(0) = Vec3(0, 0, 0);
  x.col(1) = Vec3(2 * r - overlap, 0, 0);
  x.col(2) = Vec3(0.01, 0.01, 0.01);  // a bystander that moves and triggers rebuilds
  Eigen::VectorXd radii = Eigen::VectorXd::Constant(3, r);
  Spheres s = make_spheres(x, radii, mat.density);
  s.driven.assign(3, 1);
  s.velocity.col(1) = Vec3(0, 1e-4, 0);   // slow tangential slide
  s.velocity.col(2) = Vec3(50.0, 0, 0);   // fast: moves half the skin in a few steps
  EngineParams p;
  p.dt = 1e-8;
  p.damping = 0;
  p.threads = 1;
  Engine e(s, mat, {}, p);
  e.run(1000);
  EXPECT_GE(e.neighbour_rebuilds(), 10);
  const double ks = 0.3 * normal_stiffness(mat.young, r, r);
  const double slide = 1e-4 * 1000 * 1e-8;
  // The normal turns slightly as B slides; |F_s| follows the arc length to first order.
  EXPECT_NEAR(e.pair_contacts().shear_force.col(0).norm(), ks * slide, 1e-3 * ks * slide);
}

TEST(Neighbours, PairsOfSomeSpheresAreTheBruteForcePairsInvolvingThem) {
  Vec3Array x;
  Eigen::VectorXd r;
  random_cloud(2000, 11, x, r);
  const std::vector<std::int32_t> which = {0, 5, 6, 700, 1999, 1234};
  for (double margin : {0.0, 2e-4}) {
    std::vector<SpherePair> brute;
    for (int a = 0; a < x.cols(); ++a)
      for (int b = a + 1; b < x.cols(); ++b)
        if ((std::count(which.begin(), which.end(), a) || std::count(which.begin(), which.end(), b)) &&
            (x.col(a) - x.col(b)).norm() < r[a] + r[b] + margin)
          brute.push_back({a, b});
    ASSERT_FALSE(brute.empty());
    EXPECT_EQ(find_sphere_pairs_of(x, r, margin, which), brute) << "margin " << margin;
  }
}

// A gas of spheres in a box with one wall moving in, a few of them fast (like rattlers or grains
// kicked by a membrane): the engine searches for those alone instead of rebuilding the lists.
// No contact may be missed, so the run must be bitwise the run that rebuilds at every step
// (one thread: both lists hold the touching pairs in the same sorted order).
TEST(Neighbours, RefreshingFewSpheresEqualsRebuildingEveryStep) {
  const int m = 10;
  const double r = 1e-3, spacing = 2.02e-3;
  Vec3Array x(3, m * m * m);
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j)
      for (int k = 0; k < m; ++k) x.col((i * m + j) * m + k) = Vec3(i, j, k) * spacing + Vec3::Constant(2e-3);
  Spheres s = make_spheres(x, Eigen::VectorXd::Constant(m * m * m, r), 2550.0);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0.0, 0.2);
  for (Eigen::Index i = 0; i < s.velocity.cols(); ++i) s.velocity.col(i) = Vec3(gauss(rng), gauss(rng), gauss(rng));
  for (Eigen::Index i : {17, 333, 512, 901}) s.velocity.col(i) = Vec3(3.0, -2.0, 1.5);
  Box box;
  box.lo = Vec3::Constant(0.5e-3);
  box.hi = Vec3::Constant(2e-3 + (m - 1) * spacing + 1.5e-3);
  auto walls = box_walls(box, WallMaterial{});
  walls[3].velocity = -0.2;  // the top wall (y) moves in
  EngineParams p;
  p.threads = 1;
  p.damping = 0.1;
  Engine refreshed(s, Material{}, walls, p), rebuilt(s, Material{}, walls, p);
  std::size_t collisions = 0;  // touching pairs summed over the steps
  for (int step = 0; step < 3000; ++step) {
    refreshed.step();
    rebuilt.step();
    rebuilt.invalidate_neighbours();
    collisions += refreshed.touching_pairs();
  }
  EXPECT_GT(refreshed.neighbour_refreshes(), 20);
  EXPECT_LT(refreshed.neighbour_rebuilds(), refreshed.neighbour_refreshes());
  EXPECT_GT(collisions, 30000u) << "the gas should be colliding";
  EXPECT_TRUE(refreshed.spheres().position == rebuilt.spheres().position);
  EXPECT_TRUE(refreshed.spheres().angular_velocity == rebuilt.spheres().angular_velocity);
  EXPECT_EQ(refreshed.walls()[3].force, rebuilt.walls()[3].force);
}
