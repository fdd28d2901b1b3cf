#pragma once
// Delaunay (or regular = weighted Delaunay) triangulation of a node cloud with CGAL.
#include <Eigen/Core>

#include "core/geometry.hpp"
#include "mesh/simplex_mesh.hpp"

namespace gh::mesh {

enum class Kind {
  delaunay,  // plain Delaunay of the node positions (the paper's mesh)
  regular,   // regular (weighted Delaunay, power) triangulation with weight r² per node
};

struct TriangulateOptions {
  Kind kind = Kind::delaunay;
  // Two nodes closer than duplicate_tolerance × (bounding-box diagonal) are an InputError: a P1 mesh
  // cannot carry two values at (almost) one point, and such pairs make degenerate cells.
  double duplicate_tolerance = 1e-9;
  // Boundary cells whose volume–length quality (cell_quality) is below this are peeled off the hull
  // repeatedly; 0 keeps the full convex hull. See docs/hhd.md "Mesh".
  double hull_sliver_quality = 0.02;
  // Peeling never removes more than this fraction of the mesh's volume (a safety net for odd
  // clouds; zero-volume slivers cost nothing).
  double max_peeled_fraction = 0.05;
};

struct TriangulateReport {
  Eigen::Index input_nodes = 0;
  Eigen::Index hidden_nodes = 0;      // regular triangulation only
  Eigen::Index peeled_cells = 0;      // hull slivers removed
  Eigen::Index orphan_nodes = 0;      // nodes left in no cell (hidden or peeled away)
  double seconds = 0;
};

// Triangulates `points` (dim × N, dim 2 or 3). `radii` (size N) are needed for Kind::regular and
// ignored otherwise. `is_virtual` (size N or empty = all true nodes) is copied into the mesh.
// Throws InputError for: dim not 2/3, non-finite coordinates, fewer than dim+1 points, all points
// on one plane (3D) or line (2D), duplicate points (naming both columns), missing radii.
SimplexMesh triangulate(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii,
                        const Mask& is_virtual,
                        const TriangulateOptions& options, TriangulateReport* report = nullptr);

// Removes boundary cells with quality below `min_quality`, repeatedly, so that flat slivers on the
// convex hull do not carry enormous gradients, up to `max_fraction` of the mesh's volume in all.
// Returns the number of cells removed.
Eigen::Index peel_hull_slivers(SimplexMesh& mesh, double min_quality, double max_fraction);

}  // namespace gh::mesh
