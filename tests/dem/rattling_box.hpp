#pragma once
// A small dense, rattling packing for the engine's bitwise tests (checkpoints, thread counts,
// domains): 343 spheres on a lattice, slightly overlapping, with random velocities and spins (so
// contacts open, close and slip); friction and rolling resistance (shear and moment histories);
// rough walls (wall shear histories); the two x walls servo-controlled, the top plate driven down;
// gravity, a driven sphere and an external load. And a fast gas, whose spheres cross any brick
// every few steps; and every wall value in one vector, to compare runs step by step.
#include <random>
#include <vector>

#include "dem/engine.hpp"

namespace gh::dem::testing {

inline constexpr int kSide = 7;         // 7³ = 343 spheres
inline constexpr double kSpacing = 1e-3;  // lattice spacing [m]

inline Engine make_engine(int threads, const Material& material = Material{}, bool track_energy = true) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = kSide * kSide * kSide;
  Vec3Array x(3, n);
  Eigen::VectorXd r(n);
  int k = 0;
  for (int i = 0; i < kSide; ++i)
    for (int j = 0; j < kSide; ++j)
      for (int l = 0; l < kSide; ++l, ++k) {
        x.col(k) = kSpacing * Vec3(i + 0.5, j + 0.5, l + 0.5);
        r[k] = 0.5 * kSpacing * (1.003 + 0.003 * u(rng));
      }
  Spheres s = make_spheres(x, r, 2550.0);
  for (int i = 0; i < n; ++i) {
    s.velocity.col(i) = 0.15 * Vec3(u(rng), u(rng), u(rng));
    s.angular_velocity.col(i) = (0.15 / r[i]) * Vec3(u(rng), u(rng), u(rng));
  }
  s.driven[0] = 1;
  s.velocity.col(0) = Vec3(0.05, 0.02, 0.0);
  s.external_force.col(100) = Vec3(0.0, -0.05, 0.01);
  s.external_torque.col(100) = Vec3(1e-6, 0.0, 0.0);

  Box box;
  box.hi = Vec3::Constant(kSide * kSpacing);
  auto walls = box_walls(box, WallMaterial{0.3e9, 0.3, 0.25});
  for (int w : {0, 1}) {
    walls[w].control = Wall::Control::Force;
    walls[w].target_force = 2.0;
    walls[w].servo_gain = 0.3;
    walls[w].max_speed = 0.05;
  }
  walls[3].velocity = -0.2;  // fast enough to force a rebuild every ~70 steps

  EngineParams p;
  p.threads = threads;
  p.track_energy = track_energy;
  p.gravity = Vec3(0, -9.81, 0);
  p.skin = 0.02 * 0.5 * kSpacing;  // thin, so that the lists are rebuilt every few dozen steps
  return Engine(s, material, walls, p);
}

// 300 spheres (0.3–0.5 mm) at ~3 m/s and spinning, in a 12 mm box of rough walls (the distributed
// step's cases).
inline Engine fast_gas(bool track_energy = false) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int n = 300;
  const double side = 0.012;
  Vec3Array x(3, n);
  Eigen::VectorXd r(n);
  for (int placed = 0; placed < n;) {
    const double rad = 0.0003 + 0.0002 * u(rng);
    const Vec3 c = Vec3(u(rng), u(rng), u(rng)) * (side - 2 * rad) + Vec3::Constant(rad);
    bool free = true;
    for (int j = 0; j < placed && free; ++j) free = (x.col(j) - c).norm() > r[j] + rad;
    if (!free) continue;
    x.col(placed) = c, r[placed] = rad, ++placed;
  }
  Spheres s = make_spheres(x, r, 2550.0);
  for (int i = 0; i < n; ++i) {
    s.velocity.col(i) = 3.0 * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    s.angular_velocity.col(i) = (1.0 / r[i]) * Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
  }
  Box box;
  box.hi = Vec3::Constant(side);
  EngineParams p;
  p.threads = 1;
  p.track_energy = track_energy;
  return Engine(s, Material{}, box_walls(box, WallMaterial{0.3e9, 0.3, 0.25}), p);
}

// A stuck pair that slides across domain boundaries: two touching spheres pressed together and
// sheared by opposite external loads (tangential/normal 0.10, half the Coulomb limit tan 18°, so
// the contact stays stuck through its first oscillations, with a shear and a moment history),
// the pair moving along x at 10 m/s, 11 mm in 1 500 steps, over two rows of 21 spheres at rest
// 5 and 7 mm below (out of range) that fix where the bricks are. The pair's normal is inclined, so that no cut
// falls between two spheres at the same x. No walls, no gravity.
inline constexpr int kStuckA = 42, kStuckB = 43;  // the pair's indices
inline Engine stuck_pair(bool track_energy = false) {
  const int n = 44;
  const double r = 0.5e-3;
  const Material m;
  const Vec3 normal(0.6, 0.8, 0.0), tangent(-0.8, 0.6, 0.0);
  const double press = 0.02;                                     // [N] along the normal
  const double overlap = press / normal_stiffness(m.young, r, r);  // at rest under it
  Vec3Array x(3, n);
  for (int i = 0; i < 21; ++i) {
    x.col(i) = Vec3(1.5e-3 * i, 0.0, 0.0);
    x.col(21 + i) = Vec3(0.75e-3 + 1.5e-3 * i, -2e-3, 0.0);
  }
  x.col(kStuckA) = Vec3(11e-3, 5e-3, 0.0);
  x.col(kStuckB) = x.col(kStuckA) + (2 * r - overlap) * normal;
  Spheres s = make_spheres(x, Eigen::VectorXd::Constant(n, r), 2550.0);
  for (int i : {kStuckA, kStuckB}) s.velocity.col(i) = Vec3(10.0, 0.0, 0.0);
  const Vec3 shear = 0.002 * tangent + Vec3(0.0, 0.0, 0.0005);  // on b, −shear on a
  s.external_force.col(kStuckB) = -press * normal + shear;
  s.external_force.col(kStuckA) = press * normal - shear;
  // The two shear loads at the centres are a couple; torques of half of it against it on each
  // sphere keep the pair from spinning up (the contact then carries no moment at rest).
  const Vec3 half_couple = -0.5 * (x.col(kStuckB) - x.col(kStuckA)).cross(shear);
  s.external_torque.col(kStuckA) = half_couple;
  s.external_torque.col(kStuckB) = half_couple;
  EngineParams p;
  p.threads = 1;
  p.track_energy = track_energy;
  return Engine(s, m, {}, p);
}

inline std::vector<double> wall_record(const std::vector<Wall>& walls) {
  std::vector<double> r;
  for (const Wall& w : walls)
    r.insert(r.end(), {w.position, w.velocity, w.normal_force, w.stiffness, w.work, w.force[0], w.force[1], w.force[2],
                       w.moment[0], w.moment[1], w.moment[2]});
  return r;
}

// Every field of the energy bookkeeping.
inline std::vector<double> energy_record(const Energy& e) {
  return {e.kinetic_translational, e.kinetic_rotational, e.elastic_normal, e.elastic_shear, e.elastic_rolling,
          e.friction_dissipation, e.rolling_dissipation, e.damping_dissipation, e.opening_loss, e.boundary_work,
          e.gravity_work, e.initial};
}

}  // namespace gh::dem::testing
