#pragma once
// A simplicial mesh as plain arrays: the data interface between meshing, the Helmholtz–Hodge
// decomposition and the vortex analysis. Nothing here depends on CGAL.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/geometry.hpp"

namespace gh::mesh {

// Triangles (dim 2) or tetrahedra (dim 3) over a set of nodes.
//
//   points      dim × N     node coordinates in metres, one node per column.
//   cells       (dim+1) × T node indices of each cell, one cell per column, positively oriented
//                           (det[x1−x0, x2−x0(, x3−x0)] > 0).
//   neighbours  (dim+1) × T neighbours(k, t) is the cell sharing the facet of t opposite its k-th
//                           node, or −1 when that facet lies on the mesh boundary.
//   is_virtual  N           1 for padding nodes added around the specimen (paper sec. 4.2), 0 for
//                           true nodes. True nodes always come first, in input order.
//   is_boundary N           1 for nodes on a boundary facet (or in no cell at all), else 0.
//   host_cell   N           −1 for nodes that are mesh vertices; for a node that the regular
//                           triangulation hid (its weighted point is not a vertex), the cell that
//                           contains it, so nodal fields can be interpolated there.
//   cell_pattern  optional (empty: none). The cells from first_patterned_cell on (to the end) are
//                 translates of a few reference cells, with their nodes in the same order:
//                 cell_pattern(t − first_patterned_cell) names the reference. The structured padding
//                 mesh sets it (6 Kuhn-type tetrahedra per grid cube); hhd::p1_geometry then computes
//                 the P1 gradients once per pattern instead of storing them per cell.
//
// Nodes in no cell (hidden nodes, or nodes left alone after hull slivers were peeled) carry
// is_boundary = 1 so any nodal potential is held at its boundary value there.
struct SimplexMesh {
  int dim = 3;
  Eigen::MatrixXd points;
  Eigen::MatrixXi cells;
  Eigen::MatrixXi neighbours;
  Mask is_virtual;
  Mask is_boundary;
  Eigen::VectorXi host_cell;
  Eigen::Index first_patterned_cell = 0;
  Mask cell_pattern;

  Eigen::Index node_count() const { return points.cols(); }
  Eigen::Index cell_count() const { return cells.cols(); }
};

// Signed d-volume of cell t (area in 2D). Positive for a well-formed mesh.
double cell_volume(const SimplexMesh& mesh, Eigen::Index t);

// Volume–length quality of cell t: 1 for the regular simplex, → 0 for flat (sliver) cells.
//   3D: 6√2 V / ℓ_rms³,   2D: 4√3 A / (3 ℓ_rms²),   ℓ_rms the root-mean-square edge length.
double cell_quality(const SimplexMesh& mesh, Eigen::Index t);

// Boundary facets as columns of dim node indices, oriented so that their normal
// (right-hand rule; in 2D the edge direction turned clockwise) points out of the mesh.
Eigen::MatrixXi boundary_facets(const SimplexMesh& mesh);

// Recomputes is_boundary from the neighbour table (after cells were removed).
void mark_boundary_nodes(SimplexMesh& mesh);

// The mesh's cell patterns, one entry per pattern id p: first_cell[p] is the first cell of that
// pattern (the representative whose constants stand for all), count[p] how many cells have it
// (0: the id is unused). Empty for a mesh without patterns. Throws RuntimeFailure if the patterns
// do not cover the cells from first_patterned_cell to the last one.
struct CellPatterns {
  std::vector<Eigen::Index> first_cell, count;
};
CellPatterns cell_patterns(const SimplexMesh& mesh);

}  // namespace gh::mesh
