#pragma once
// The padded mesh of docs/hhd.md "Mesh of the padding": Delaunay only where the grains are, a
// structured Kuhn (Freudenthal) tetrahedralisation of the regular padding grid everywhere else,
// glued conformingly.
#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/geometry.hpp"
#include "mesh/simplex_mesh.hpp"
#include "mesh/triangulate.hpp"

namespace gh::mesh {

// A regular 3D grid of nodes origin + spacing·(i, j, k), 0 ≤ i,j,k < size, x fastest. node[g] is the
// mesh node (column of `points`) at grid index g = i + size.x·(j + size.y·k), or −1 where the grid
// node was left out (the hole around the true nodes). The nodes that are present must lie exactly
// on the grid (no jitter).
struct PaddingGrid {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  double spacing = 0;
  Eigen::Vector3i size = Eigen::Vector3i::Zero();
  std::vector<int> node;
};

struct PaddedMeshReport {
  Eigen::Index delaunay_nodes = 0;   // true nodes + grid nodes on the hole's boundary
  Eigen::Index delaunay_cells = 0;   // cells of the hole (Delaunay)
  Eigen::Index structured_cells = 0; // Kuhn tets (6 per grid cube) outside the hole
  Eigen::Index flipped_cubes = 0;    // interface cubes split differently to match the Delaunay side
};

// Meshes points = [true nodes | grid nodes] (true nodes are the columns with is_virtual == 0 and must
// come first). The left-out grid nodes must form a box of grid indices (the hole); the true nodes
// must lie strictly inside the box R of grid cubes that touch it. Then:
//   - R is meshed by the Delaunay (or regular) triangulation of the true nodes and the grid nodes on
//     ∂R (its hull is exactly R; every ∂R grid square is split into two triangles);
//   - every other grid cube is split into the 6 Kuhn tetrahedra around its main diagonal
//     (corner (0,0,0) to (1,1,1)); a cube that shares a face with R whose diagonal the Delaunay side
//     chose differently is split instead into the 6 tetrahedra of the cone from the diagonal's end
//     off that face, which matches Kuhn on its other 5 faces and the Delaunay side on the shared one.
// The mesh is conforming (every interior facet is shared by exactly two cells), and the cells are
// ordered: R's cells first, then 6 per cube. Returns no mesh (with the reason) if the layout is not
// as described (then the caller triangulates everything instead).
struct PaddedMesh {
  std::optional<SimplexMesh> mesh;  // none if the layout is not as described
  std::string why;                  // then: the reason
  TriangulateReport report;         // of the whole mesh (the Delaunay part's hidden and orphan nodes)
  PaddedMeshReport padded;
};
PaddedMesh triangulate_padded(const Eigen::MatrixXd& points, const Eigen::VectorXd& radii, const Mask& is_virtual,
                              const PaddingGrid& grid, const TriangulateOptions& options);

// Facets shared by other than two cells, or by two cells that are not recorded as neighbours, or
// boundary facets that are recorded as shared (0 for a conforming mesh with a consistent neighbour
// table). Sorts all facets: for tests and checks, not for the hot path.
Eigen::Index count_nonconforming_facets(const SimplexMesh& mesh);

}  // namespace gh::mesh
