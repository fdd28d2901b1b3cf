#pragma once
// A gauge-free check of the vortex centres (issue 17). The extrema of v_z depend on the gauge of the
// vector potential (v and v + ∇φ have the same curl); the solenoidal displacement r = ∇×v itself
// does not. From r, averaged from the cells (cells.csv curlv_x, curlv_y) to the nodes and sampled on
// the section like the potential, central differences on the grid give
//   ω = ∂_x r_y − ∂_y r_x,   s_n = ∂_x r_x − ∂_y r_y,   s_s = ∂_x r_y + ∂_y r_x,
//   W = s_n² + s_s² − ω²    (the Okubo–Weiss parameter: W < 0 where rotation dominates strain).
// A vortex centre is confirmed when, averaged over its core disc (radius ρ* = diameter/2 where the
// size is measured, else one grid spacing), W < 0 and ω has the sign of its kind (right: ω < 0).
// The base rate is the fraction of the section's valid points with W < 0 and ω of either sign:
// a randomly placed centre of a random kind is confirmed with a probability of about half of it.
#include <Eigen/Core>

#include "vortices/extrema.hpp"

namespace gh::vortices {

// The in-plane components of r on a section (NaN where masked).
struct FlowMaps {
  GridMap rx, ry;
};

struct CoreCheck {
  double vorticity = 0;    // mean ω over the core disc
  double okubo_weiss = 0;  // mean W over it
  bool confirmed = false;
};

CoreCheck check_core(const FlowMaps& flow, const Extremum& e);
// Fraction of the valid points (where all four neighbours are valid too) with W < 0.
double rotation_dominated_fraction(const FlowMaps& flow);

// The volume-weighted mean of a per-cell quantity over the cells of each node (NaN at nodes in no
// cell). cells: one simplex per column; values and volume: one per cell.
Eigen::VectorXd nodal_average(Eigen::Index node_count, const Eigen::MatrixXi& cells, const Eigen::VectorXd& values,
                              const Eigen::VectorXd& volume);

}  // namespace gh::vortices
