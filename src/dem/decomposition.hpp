#pragma once
// Spatial domain decomposition for the DEM on many processes (issue 21; docs/status.md has the
// plan): the box is cut into one brick per rank by recursive coordinate bisection (RCB) of the
// sphere centres, each cut at the weighted quantile that gives its two sides work in proportion to
// their rank counts, along the longest axis that can take it. No brick is narrower than the
// interaction range (2·R_max + skin) in any direction, so a sphere's candidates lie in its own
// brick or in the ghost layer of width `range` around it — the condition under which LAMMPS's
// balancing lost atoms when it was not enforced.
//
// Pure geometry: no MPI, no threads; the same input gives the same bricks on every rank.
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"

namespace gh::dem {

struct Decomposition {
  // The RCB tree: node 0 is the root; a leaf holds its rank, an inner node its cut (points with
  // x[axis] < at go to `below`, the others to `above`).
  struct Node {
    int axis = -1;  // −1: a leaf
    double at = 0.0;
    int below = -1, above = -1;
    int rank = -1;
  };
  Box domain;
  double min_width = 0.0;
  std::vector<Node> nodes;
  std::vector<Box> bricks;  // by rank; they tile the domain

  int ranks() const { return static_cast<int>(bricks.size()); }
  // The rank whose brick holds p (points outside the domain go to the nearest brick along each cut).
  int owner_of(const Vec3& p) const;
};

// Cuts `domain` into `ranks` bricks, each at least `min_width` wide along every axis, balancing the
// sum of `weight` over the centres `x` in each brick (the domains weigh a sphere 1 + its touching
// contacts: dem/domains.hpp, decompose). Each cut splits the ranks ⌊r/2⌋ : ⌈r/2⌉ and sits
// halfway between the two centres on either side of the weighted quantile r_below/r (clamped to
// keep both sides min_width wide); the axis is the longest one along which both sides can still be
// split into their own ranks' bricks (their width ≥ ranks_on_that_side · min_width, a sufficient
// test). Throws InputError naming the sizes when no axis can (too many ranks for the box).
Decomposition bisect(const Vec3Array& x, const Eigen::VectorXd& weight, const Box& domain, int ranks,
                     double min_width);

// Distance from p to the brick (0 inside it).
double distance_to(const Box& brick, const Vec3& p);

// The spheres that rank `rank` needs besides its own: those owned elsewhere whose centres lie
// within `range` of its brick (a sphere in the brick then has all its candidates, |x_a − x_b| <
// R_a + R_b + skin ≤ range, among its own and these). Sorted by index.
std::vector<std::int32_t> ghosts_of(const Decomposition& d, int rank, const Vec3Array& x, double range);

}  // namespace gh::dem
