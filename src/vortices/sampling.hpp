#pragma once
// Sampling a P1 (piecewise-linear, nodal) field of a simplicial mesh on a regular grid.
//
// 3D: the out-of-plane component v_z of the HHD's vector potential, on planes z = const (sections);
// 2D: the scalar potential itself, on the xy plane. Inside each simplex the value is the exact linear
// (barycentric) interpolation of its nodal values. A grid point is masked (NaN) when it lies outside
// the mesh or only in simplices whose nodes are all virtual (the HHD's padding nodes).
//
// Meshes are plain Eigen arrays so that this module does not depend on the HHD's own structs:
// points one per column, simplices one per column (node indices into the points), values one per node.
#include <Eigen/Core>
#include <vector>

#include "core/geometry.hpp"

namespace gh::vortices {

using Tets = Eigen::Matrix<int, 4, Eigen::Dynamic>;
using Triangles = Eigen::Matrix<int, 3, Eigen::Dynamic>;
// Node flags are a gh::Mask (core/geometry.hpp): is_virtual(i) = 1 if node i is a virtual (padding)
// node. An empty mask means "all nodes are true".

// A regular grid in the xy plane: node (i, j) at (x0 + i·spacing, y0 + j·spacing).
struct GridSpec {
  double x0 = 0, y0 = 0;
  double spacing = 0;
  Eigen::Index nx = 0, ny = 0;
};

// Values of a field on a GridSpec in the plane z (z = 0 for 2D meshes); values(i, j), NaN = masked.
struct GridMap {
  GridSpec grid;
  double z = 0;
  Eigen::MatrixXd values;

  double x(Eigen::Index i) const { return grid.x0 + static_cast<double>(i) * grid.spacing; }
  double y(Eigen::Index j) const { return grid.y0 + static_cast<double>(j) * grid.spacing; }
  Eigen::Index valid_count() const;
};

// The smallest grid of the given spacing whose first node is the lower-left corner of the true nodes'
// xy bounding box and which covers that box (the last node may lie up to one spacing beyond it).
// `xy` holds at least the x and y rows of the points. InputError if spacing ≤ 0 or no true node.
GridSpec grid_covering_true_nodes(const Eigen::MatrixXd& xy, const Mask& is_virtual, double spacing);

// z-range [min, max] of the true nodes. InputError if there is none.
std::pair<double, double> true_depth_range(const Eigen::Matrix3Xd& points, const Mask& is_virtual);

// The paper's three sections: front side (z_min + inset), mid-depth, rear side (z_max − inset).
// "Front" is the smaller z. The inset keeps a section inside the true nodes' hull when there is no
// padding (a plane exactly at z_min only touches the hull at a few nodes).
std::vector<double> paper_sections(double z_min, double z_max, double inset);

// n ≥ 1 evenly spaced depths from z_min + inset to z_max − inset, both included (n = 1: mid-depth).
std::vector<double> even_sections(double z_min, double z_max, int n, double inset);

// Samples `values` (one per node) on `grid` in each plane z = depths[k]; result[k] belongs to
// depths[k]. One pass over the tetrahedra serves all depths: each tetrahedron is rasterised into the
// grid points of every section it crosses, so the cost is O(#tets + #tet–section crossings·grid points
// per crossing), without a global point-location structure.
std::vector<GridMap> sample_sections(const Eigen::Matrix3Xd& points, const Tets& tets, const Eigen::VectorXd& values,
                                     const Mask& is_virtual, const std::vector<double>& depths,
                                     const GridSpec& grid);

// 2D: samples `values` on `grid` in the mesh's own plane (result z = 0).
GridMap sample_plane(const Eigen::Matrix2Xd& points, const Triangles& triangles, const Eigen::VectorXd& values,
                     const Mask& is_virtual, const GridSpec& grid);

// Median over true nodes of the distance to the nearest true node joined to it by a mesh edge. On a
// packing this is about the mean grain diameter d50 (touching grains), so half of it is the default
// grid spacing d50/2. `cells` has one simplex per column (3 or 4 rows). InputError if no true edge.
double median_nearest_true_neighbour(const Eigen::MatrixXd& points, const Eigen::MatrixXi& cells,
                                     const Mask& is_virtual);

}  // namespace gh::vortices
