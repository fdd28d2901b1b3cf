// The engine's 2D mode (EngineParams::planar): centres stay in their plane, spheres turn about z
// only, and the in-plane motion is that of the contact law (analytic disc cases).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dem/checkpoint.hpp"
#include "dem/engine.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

EngineParams planar_params(double dt, double damping = 0.0, int threads = 1) {
  EngineParams p;
  p.dt = dt;
  p.damping = damping;
  p.threads = threads;
  p.planar = true;
  return p;
}

}  // namespace

// Two discs colliding head on along a line inclined in the plane, one of them given an
// out-of-plane velocity and spin that the plane removes: half a period π·sqrt(m*/K_n) of contact,
// restitution 1 undamped, the plane's coordinate unchanged, no spin.
TEST(Planar, TwoDiscsCollideAsTheLinearSpringSays) {
  Material mat;
  mat.friction_angle = std::atan(0.5);
  const double ra = 1e-3, rb = 1.6e-3, v0 = 0.05, z = 0.0123;
  const Vec3 dir = Vec3(3, 4, 0) / 5.0;
  Vec3Array x(3, 2);
  x.col(0) = Vec3(0, 0, z);
  x.col(1) = x.col(0) + (ra + rb + 1e-6) * dir;
  Eigen::VectorXd r(2);
  r << ra, rb;
  Spheres s = make_spheres(x, r, mat.density);
  s.velocity.col(0) = v0 * dir + Vec3(0, 0, 0.3);  // v_z and ω_x, ω_y: not motions of the plane
  s.velocity.col(1) = -v0 * dir;
  s.angular_velocity.col(0) = Vec3(5, -7, 0);
  const double ma = s.mass[0], mb = s.mass[1], mstar = ma * mb / (ma + mb);
  const double duration = M_PI * std::sqrt(mstar / normal_stiffness(mat.young, ra, rb));
  const double dt = duration / 2000.0;
  Engine e(s, mat, {}, planar_params(dt));
  double t_start = -1, t_end = -1;
  for (int i = 0; i < 20000 && t_end < 0; ++i) {
    e.step();
    const bool touching = e.touching_pairs() > 0;
    if (touching && t_start < 0) t_start = e.time() - dt;
    if (!touching && t_start >= 0) t_end = e.time() - dt;
  }
  ASSERT_GT(t_end, 0) << "discs never separated";
  EXPECT_NEAR(t_end - t_start, duration, 2.0 * dt);
  const Vec3 va = e.spheres().velocity.col(0), vb = e.spheres().velocity.col(1);
  EXPECT_NEAR(va.dot(dir), (v0 * (ma - mb) - 2 * mb * v0) / (ma + mb), 1e-4 * v0);
  EXPECT_NEAR((vb - va).dot(dir), 2 * v0, 1e-4 * v0);  // restitution 1
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(e.spheres().position(2, i), z);
    EXPECT_EQ(e.spheres().velocity(2, i), 0.0);
    EXPECT_EQ(e.spheres().angular_velocity(0, i), 0.0);
    EXPECT_EQ(e.spheres().angular_velocity(1, i), 0.0);
  }
}

// A disc launched without spin along a rough floor slides, friction μ·m·g slowing it and spinning it
// up, until its contact point stops: at t* = 2·v0/(7·μ·g) it rolls at v* = 5/7·v0, ω* = −v*/R
// (I = 2/5·m·R²). Gravity has an out-of-plane part that, without the plane, would make it slide
// off sideways and share the friction between the two slip directions.
TEST(Planar, SlidingDiscRollsAtFiveSeventhsOfItsSpeed) {
  Material mat;
  WallMaterial floor;
  floor.friction_angle = std::atan(0.4);
  const double mu = 0.4, g = 50.0, r = 1e-3, v0 = 0.02;
  Vec3Array x(3, 1);
  Eigen::VectorXd radius(1);
  radius << r;
  Spheres probe = make_spheres(Vec3Array::Zero(3, 1), radius, mat.density);
  const double m = probe.mass[0];
  const double kn = sphere_wall_physics(floor, r).kn;
  x.col(0) = Vec3(0, r - m * g / kn, 0);  // resting on the floor at its static overlap
  Spheres s = make_spheres(x, radius, mat.density);
  s.velocity.col(0) = Vec3(v0, 0, 0);
  Wall w;
  w.axis = 1, w.side = +1, w.position = 0.0, w.material = floor;
  const double t_star = 2 * v0 / (7 * mu * g);
  EngineParams p = planar_params(0.02 * std::sqrt(m / kn));
  p.gravity = Vec3(0, -g, 0.5 * g);
  Engine e(s, mat, {w}, p);
  double slip_ends = -1;
  while (e.time() < 3 * t_star) {
    e.step();
    const double slip = e.spheres().velocity(0, 0) + r * e.spheres().angular_velocity(2, 0);
    if (slip_ends < 0 && slip < 1e-3 * v0) slip_ends = e.time();
  }
  EXPECT_NEAR(slip_ends, t_star, 0.02 * t_star);
  // Rolling: the shear spring holds the contact point; the centre's speed oscillates about v* by
  // the spring's small elastic slip, so v* is taken as the mean over the last t*.
  double v_sum = 0, w_sum = 0;
  long n = 0;
  while (e.time() < 4 * t_star) {
    e.step();
    v_sum += e.spheres().velocity(0, 0), w_sum += e.spheres().angular_velocity(2, 0), ++n;
  }
  EXPECT_NEAR(v_sum / n, 5.0 / 7.0 * v0, 2e-3 * v0);
  EXPECT_NEAR(w_sum / n, -5.0 / 7.0 * v0 / r, 2e-3 * v0 / r);
  EXPECT_EQ(e.spheres().position(2, 0), 0.0);
  EXPECT_EQ(e.spheres().angular_velocity(0, 0), 0.0);
  EXPECT_EQ(e.spheres().angular_velocity(1, 0), 0.0);
}

namespace {

// A frictional, rolling-resistant gas of discs in a box closed by four walls (one moving in),
// under gravity. `out_of_plane`: random out-of-plane velocities and spins to start and gravity
// partly out of the plane, which only the plane's reaction keeps from acting.
Engine planar_gas(int threads, bool planar = true, bool out_of_plane = true) {
  Material mat;
  const int n = 150;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Vec3Array x(3, n);
  Eigen::VectorXd r(n);
  for (int i = 0; i < n; ++i) {
    r[i] = 0.8e-3 + 0.4e-3 * u(rng);
    x.col(i) = Vec3(2.5e-3 * (i % 10) + 1.5e-3, 2.5e-3 * (i / 10) + 1.5e-3, 0.001);
  }
  Spheres s = make_spheres(x, r, mat.density);
  for (int i = 0; i < n; ++i) {
    const Vec3 v(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5), w(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    s.velocity.col(i) = out_of_plane ? v : Vec3(v.x(), v.y(), 0.0);
    s.angular_velocity.col(i) = 100.0 * (out_of_plane ? w : Vec3(0.0, 0.0, w.z()));
  }
  Box box;
  box.lo = Vec3(0, 0, -1);
  box.hi = Vec3(0.026, 0.04, 1);
  WallMaterial rough;
  rough.friction_angle = 0.3;
  std::vector<Wall> walls = box_walls(box, rough);
  walls.resize(4);  // x and y only: no walls in z
  walls[3].velocity = -0.05;
  EngineParams p = planar_params(0.2 * p_wave_time_step(s, mat), 0.1, threads);
  p.planar = planar;
  p.gravity = Vec3(0, -50.0, out_of_plane ? 20.0 : 0.0);  // a pile settles within the run
  p.track_energy = true;
  return Engine(std::move(s), mat, std::move(walls), p);
}

}  // namespace

// Many steps of collisions, friction, rolling resistance, damping and a moving wall: every centre
// keeps its z bit for bit, v_z and ω_x, ω_y stay exactly zero, the energy balance closes (the
// plane's reaction does no work), and the motion is bit for bit that of the 3D engine on the same
// layer started without out-of-plane motion and loads (which the 3D law then never creates). At
// one and at two threads.
TEST(Planar, AGasOfDiscsStaysInItsPlaneExactly) {
  for (int threads : {1, 2}) {
    Engine e = planar_gas(threads);
    Engine flat = planar_gas(threads, false, false);
    e.run(80000);
    flat.run(80000);
    ASSERT_GT(e.touching_pairs(), 50u);
    const Spheres& s = e.spheres();
    for (Eigen::Index i = 0; i < static_cast<Eigen::Index>(s.size()); ++i) {
      ASSERT_EQ(s.position(2, i), 0.001) << "sphere " << i;
      ASSERT_EQ(s.velocity(2, i), 0.0);
      ASSERT_EQ(s.angular_velocity(0, i), 0.0);
      ASSERT_EQ(s.angular_velocity(1, i), 0.0);
      ASSERT_EQ(s.rotation(0, i), 0.0);
      ASSERT_EQ(s.rotation(1, i), 0.0);
    }
    EXPECT_EQ(s.position, flat.spheres().position);
    EXPECT_EQ(s.angular_velocity, flat.spheres().angular_velocity);
    const Energy& en = e.energy();
    EXPECT_GT(en.friction_dissipation, 0.0);
    EXPECT_GT(en.rolling_dissipation, 0.0);
    EXPECT_EQ(en.damping_dissipation, flat.energy().damping_dissipation);
    EXPECT_EQ(en.balance_error(), flat.energy().balance_error());
    const double scale = en.initial + std::abs(en.boundary_work) + std::abs(en.gravity_work);
    EXPECT_NEAR(en.balance_error(), 0.0, 1e-3 * scale);
  }
}

// The mode is part of a checkpoint: a loaded engine is planar and continues bit for bit.
TEST(Planar, CheckpointKeepsThePlane) {
  Engine a = planar_gas(1);
  a.run(500);
  ArchiveWriter w;
  save_engine(a, w);
  ArchiveReader r(w.bytes(), "memory");
  Engine b = load_engine(r);
  EXPECT_TRUE(b.params().planar);
  a.run(500);
  b.run(500);
  EXPECT_EQ(a.spheres().position, b.spheres().position);
  EXPECT_EQ(a.spheres().angular_velocity, b.spheres().angular_velocity);
}
