// YADE's unbalanced force ratio counts every force that moves a sphere: a grain held against a
// wall by an external load (a membrane's pressure) is in equilibrium, not unbalanced.
#include <gtest/gtest.h>

#include "dem/engine.hpp"

using namespace gh;
using namespace gh::dem;

namespace {
Wall floor_at_zero() {  // the plane z = 0, spheres above it
  Wall w;
  w.axis = 2;
  w.side = +1;
  w.position = 0.0;
  return w;
}
}  // namespace

TEST(UnbalancedForce, ExternalLoadBalancedByAWallIsEquilibrium) {
  const double r = 1e-3;
  Vec3Array c(3, 1);
  c.col(0) = Vec3(0.0, 0.0, r);  // touching the floor z = 0
  Spheres s = make_spheres(c, Eigen::VectorXd::Constant(1, r), 2650.0);
  s.external_force.col(0) = Vec3(0, 0, -0.5);  // pressed onto the floor [N]
  Engine e(std::move(s), Material{}, {floor_at_zero()}, {.dt = 0.0, .damping = 0.7});
  e.run(4000);
  // At rest the wall's reaction equals the load, so nothing is unbalanced.
  EXPECT_NEAR(e.walls()[0].normal_force, 0.5, 1e-6);
  EXPECT_LT(e.unbalanced_force_ratio(), 1e-6);
  // The same contact force without the load that balances it is wholly unbalanced.
  e.spheres_mutable().external_force.setZero();
  EXPECT_NEAR(e.unbalanced_force_ratio(), 1.0, 1e-6);
}

// A driven sphere is held by its driver: its net force is not out of balance. Two spheres pressed
// onto the floor, one driven: at rest the ratio is that of the free one alone (0); counting the
// driven one, whose load the floor does not balance, it would be 1/2.
TEST(UnbalancedForce, DrivenSpheresAreHeldNotUnbalanced) {
  const double r = 1e-3;
  Vec3Array c(3, 2);
  c.col(0) = Vec3(0.0, 0.0, r);
  c.col(1) = Vec3(0.01, 0.0, 0.9 * r);  // driven, pressed 0.1 r into the floor
  Spheres s = make_spheres(c, Eigen::VectorXd::Constant(2, r), 2650.0);
  s.external_force.col(0) = Vec3(0, 0, -0.5);
  s.driven[1] = 1;
  Engine e(std::move(s), Material{}, {floor_at_zero()}, {.dt = 0.0, .damping = 0.7});
  e.run(4000);
  EXPECT_LT(e.unbalanced_force_ratio(), 1e-6);
  e.spheres_mutable().driven[1] = 0;  // the same forces with both counted: the pressed one's is unbalanced
  EXPECT_GT(e.unbalanced_force_ratio(), 0.3);
}
