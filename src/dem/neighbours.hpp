#pragma once
// Neighbour search: candidate pairs of spheres whose surfaces are closer than a margin (the
// Verlet skin), found with a uniform cell grid. Candidates are what the force loop examines each
// step; the engine (dem/engine.cpp) keeps them valid as spheres move, refreshing the few spheres
// that moved far and rebuilding everything when many did.
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"
#include "dem/wall.hpp"

namespace gh::dem {

struct SpherePair {
  std::int32_t a, b;  // a < b
  bool operator<(const SpherePair& o) const { return a != o.a ? a < o.a : b < o.b; }
  bool operator==(const SpherePair& o) const { return a == o.a && b == o.b; }
};

// All pairs (a < b) with |x_a − x_b| < R_a + R_b + margin, sorted by (a, b).
std::vector<SpherePair> find_sphere_pairs(const Vec3Array& x, const Eigen::VectorXd& r, double margin);

// The pairs of that kind with at least one sphere in `which` (the others need not be looked at),
// sorted by (a, b), each once.
std::vector<SpherePair> find_sphere_pairs_of(const Vec3Array& x, const Eigen::VectorXd& r, double margin,
                                             const std::vector<std::int32_t>& which);

struct SphereWallPair {
  std::int32_t sphere, wall;
  bool operator<(const SphereWallPair& o) const { return wall != o.wall ? wall < o.wall : sphere < o.sphere; }
  bool operator==(const SphereWallPair& o) const { return sphere == o.sphere && wall == o.wall; }
};

// Distance from a sphere's surface to a wall's plane placed at `wall_position` (< 0: beyond it).
inline double wall_gap(const Wall& wall, double wall_position, const Vec3& x, double r) {
  return wall.side * (x[wall.axis] - wall_position) - r;
}

// All (sphere, wall) with the sphere's surface closer than `margin` to the wall's plane (or
// beyond it), sorted by (wall, sphere).
std::vector<SphereWallPair> find_wall_pairs(const Vec3Array& x, const Eigen::VectorXd& r,
                                            const std::vector<Wall>& walls, double margin);

}  // namespace gh::dem
