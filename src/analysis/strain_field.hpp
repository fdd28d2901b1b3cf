#pragma once
// The strain field of a snapshot from its grains' displacements on the Delaunay cells of their
// centres (docs/analysis.md, "Strain of the Delaunay cells"): in each tetrahedron the displacement
// u = x − x_ref of its four centres is interpolated linearly, so its gradient G = ∂u/∂x is constant
// there, and ε = ½(G + Gᵀ) (small strain, extension positive). The hull's flat slivers are peeled
// as for the HHD (mesh/triangulate.hpp), so they do not carry enormous gradients. A 2D snapshot
// (a layer in plane motion) is triangulated in its plane: ε has its in-plane block only, and a
// triangle's volume is its area × the layer's thickness.
#include <Eigen/Core>

#include "analysis/cell_maps.hpp"
#include "analysis/snapshot.hpp"
#include "mesh/simplex_mesh.hpp"

namespace gh::analysis {

struct StrainField {
  mesh::SimplexMesh mesh;                          // the Delaunay cells of the centres
  Eigen::Matrix<double, 9, Eigen::Dynamic> strain; // ε per cell, row-major 3 × 3
  Eigen::VectorXd volume;                          // the cells' volumes [m³]
};

// InputError if the snapshot has no displacement columns (ux, uy, uz) or its centres cannot be
// triangulated (fewer than four, all on a plane, duplicates).
StrainField delaunay_strain(const Snapshot& snapshot);

// tr ε: the volumetric strain, positive in dilation.
inline double volumetric_strain(const Eigen::Matrix3d& e) { return e.trace(); }
// sqrt((ε_xx − ε_yy)² + (2ε_xy)²): the largest engineering shear strain in the x–y plane (γ for a
// simple shear of amount γ).
double in_plane_shear_strain(const Eigen::Matrix3d& e);

// The volume-weighted mean of ε over the cells whose centroid lies in each averaging cell of `maps`
// (its grid, cell size and slice), as the volumetric and the in-plane shear strain; NaN where the
// coordination map is NaN or no cell's centroid falls in.
struct StrainMaps {
  Eigen::ArrayXXd volumetric, shear;
};
StrainMaps strain_maps(const StrainField& field, const CellMaps& maps);

}  // namespace gh::analysis
