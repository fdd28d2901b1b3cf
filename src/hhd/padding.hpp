#pragma once
// Virtual (padding) nodes around the specimen, paper sec. 4.2: a regular grid of artificial nodes
// out to a distance D around the true nodes, each carrying a Gaussian average of the true nodes'
// vectors, so that the N-P boundary conditions act far from the grains.
#include <Eigen/Core>
#include <cstdint>

#include "core/geometry.hpp"
#include "mesh/structured.hpp"

namespace gh::hhd {

struct VirtualOptions {
  bool enabled = true;
  double distance = 0.05;  // D [m]: the grid extends this far beyond the true nodes' bounding box
  double spacing = 0.001;  // s [m]: grid spacing
  double radius = 0.08;    // R [m]: Gaussian averaging radius (kernel cut-off; σ = R/3)
  // Grid nodes closer than this to the true nodes' bounding box are left out (negative: = spacing),
  // so no virtual node lands on top of a grain centre.
  double margin = -1;
  // Each virtual node is moved by a uniform random offset of up to ±jitter·s per axis (fixed seed;
  // coordinates on the padded box's outer faces stay, so the mesh boundary is still that box).
  // A perfectly regular grid is the worst case for Delaunay: every insphere test is degenerate and
  // falls back to exact arithmetic (2× slower meshing at 85 000 virtual nodes); the offsets make
  // slightly worse cells, though (≈30 % more AMG iterations). 0 keeps the exact grid.
  double jitter = 0.25;
};

struct Padded {
  Eigen::MatrixXd points;        // dim × (N + V): true nodes first, in input order
  Eigen::MatrixXd displacement;  // dim × (N + V)
  Mask is_virtual;
  Eigen::Index virtual_count = 0;
  Eigen::Index virtual_without_weight = 0;  // virtual nodes with no true node in reach (vector set to 0)
  Eigen::Vector3i grid_size = Eigen::Vector3i::Ones();
  // 3D: the grid and which node sits at each grid index (−1 in the hole), for the structured
  // padding mesh (mesh::triangulate_padded); empty in 2D or without padding.
  mesh::PaddingGrid grid;
  double seconds = 0;
};

// The Gaussian average at x of the true nodes' vectors d_j:
//   ξ(x) = Σ_j w(x − x_j) d_j / Σ_j w(x − x_j),  w(r) = Π_a g(r_a),
//   g(t) = exp(−t²/(2σ²)) − exp(−R²/(2σ²)) for |t| < R, else 0, σ = R/3.
// (A Gaussian is separable; cutting it off per axis at |r_a| = R keeps it separable, and the shift
// by g's value at R, e^{−4.5} ≈ 0.011, makes it continuous there.)
// pad_with_virtual_nodes evaluates it on the grid by depositing each true node on its 2^dim grid
// neighbours with (bi)linear weights and convolving the grid with g along each axis, then
// interpolates numerator and denominator multilinearly at the (jittered) virtual node; both steps
// change the result by a relative O((s/σ)²).
Padded pad_with_virtual_nodes(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement, const VirtualOptions& options);

// The same average evaluated directly (O(N) per query), for checks and small inputs.
Eigen::MatrixXd gaussian_average_direct(const Eigen::MatrixXd& points, const Eigen::MatrixXd& displacement,
                                        const Eigen::MatrixXd& queries, double radius);

}  // namespace gh::hhd
