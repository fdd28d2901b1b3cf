#pragma once
// Geometric mesh-quality statistics (the stiffness-matrix sign statistics live in hhd/operators).
#include <Eigen/Core>

#include "mesh/simplex_mesh.hpp"

namespace gh::mesh {

struct QualityStats {
  Eigen::Index cells = 0;
  Eigen::Index nodes = 0;
  Eigen::Index boundary_nodes = 0;
  double min_quality = 0;     // cell_quality: 1 regular simplex, 0 flat
  double median_quality = 0;
  double fraction_below_0_1 = 0;   // "slivers": quality < 0.1
  double fraction_below_0_01 = 0;  // near-flat cells
  double min_volume = 0, max_volume = 0;
};

QualityStats quality_stats(const SimplexMesh& mesh);

}  // namespace gh::mesh
