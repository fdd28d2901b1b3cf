#pragma once
// The particles: a structure of arrays, one array per quantity, indexed by sphere. 3-vectors are
// stored as columns of Eigen 3×N matrices (x,y,z of one sphere together), because every kernel
// reads all three components of a sphere at once; each quantity is its own contiguous array so a
// kernel streams only what it needs. Spheres [0, owned) belong to this process; a later MPI
// domain decomposition appends ghost copies of neighbours' spheres after them.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"

namespace gh::dem {

struct Spheres {
  std::vector<std::int64_t> id;  // global identity (input row), survives reordering and migration
  Eigen::VectorXd radius;        // R [m]
  Eigen::VectorXd mass;          // m [kg]
  Eigen::VectorXd inertia;       // I = 2/5·m·R² [kg m²]
  Vec3Array position;            // x [m], at integer time steps
  Vec3Array velocity;            // v [m/s], at half steps (leapfrog): v(t − dt/2) before a step
  Vec3Array angular_velocity;    // ω [rad/s], at half steps
  Eigen::Matrix4Xd orientation;  // unit quaternion (w, x, y, z) per sphere, body → world
  Vec3Array rotation;            // cumulative rotation vector Σ ω·dt since the reference state [rad]
  Vec3Array reference_position;  // positions at the reference state (displacement = x − x_ref)
  Vec3Array force;               // net contact + wall force of the last step, before damping [N]
  Vec3Array torque;              // net moment of the last step, before damping [N m]
  // Loads applied by a scenario (membrane pressure, test loads), constant until changed.
  Vec3Array external_force;      // [N]
  Vec3Array external_torque;     // [N m]
  // Kinematically driven spheres: forces do not change their velocity and angular velocity
  // (which the caller prescribes); the work the contacts do on them counts as boundary work.
  std::vector<std::uint8_t> driven;

  std::size_t size() const { return static_cast<std::size_t>(radius.size()); }
  Vec3Array displacement() const { return position - reference_position; }
  // Makes the current state the reference for displacements and cumulative rotations.
  void reset_reference();
};

// The same spheres reordered along a space-filling (Morton) curve of cells about one largest
// diameter wide, so that spheres close in space are close in memory: the contact loop then reads
// neighbours from cache instead of memory. `id` keeps each sphere's identity.
Spheres sort_spatially(const Spheres& s);

// Spheres at rest at the given centres, mass and inertia from the density.
Spheres make_spheres(const Vec3Array& centres, const Eigen::VectorXd& radii, double density);

}  // namespace gh::dem
