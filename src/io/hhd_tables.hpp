#pragma once
// The HHD stage's files in one place, so that its writer (hhd/output.cpp) and the vortex stage's
// reader (vortices/io.cpp) use the same names:
//   nodes.csv  x,y,z,u,vx,vy,vz,virtual (3D) | x,y,u,v,virtual (2D): every mesh node
//   cells.csv  n0..n<d>, volume|area, xi_*, gradu_*, curlv_*, h_* (only with `hhd --cells-csv`)
//   null.csv   node,s0,s1,...: the surrogates' potentials on the nodes of the written cells
//   mesh.xdmf + mesh.h5  the same cells for ParaView; group /mesh with points, cells, the node
//              arrays u, v (2D: psi), virtual and the cell arrays xi, grad_u, curl_v, h,
//              volume (2D: area), true_cell
// and the parallel CSV formatting these large tables are written with.
#include <string>
#include <vector>

namespace gh::io {

std::vector<std::string> node_columns(int dim);
// The column of the out-of-plane potential: vz (3D) or v (2D).
inline const char* node_potential_column(int dim) { return dim == 3 ? "vz" : "v"; }
std::vector<std::string> cell_columns(int dim);
inline const char* cell_measure_name(int dim) { return dim == 3 ? "volume" : "area"; }
std::vector<std::string> null_columns(long surrogates);

// mesh.h5: the grid's group and its datasets.
inline constexpr const char* kMeshGrid = "mesh";
inline std::string mesh_dataset(const std::string& array) { return std::string("/") + kMeshGrid + "/" + array; }

}  // namespace gh::io
