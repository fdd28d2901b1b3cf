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
