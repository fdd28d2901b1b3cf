#pragma once
// A small dense, rattling packing for the engine's bitwise tests (checkpoints, thread counts,
// domains): 343 spheres on a lattice, slightly overlapping, with random velocities and spins (so
// contacts open, close and slip); friction and rolling resistance (shear and moment histories);
// rough walls (wall shear histories); the two x walls servo-controlled, the top plate driven down;
// gravity, a driven sphere and an external load.
#include <random>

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

}  // namespace gh::dem::testing
