#pragma once
// Files written by `grainhodge hhd`: nodes.csv, cells.csv, summary.json and the ParaView pair
// mesh.xdmf + mesh.h5 (core/xdmf.hpp).
#include <filesystem>

#include "core/json.hpp"
#include "hhd/decompose.hpp"

namespace gh::hhd {

// nodes.csv: x,y,z,u,vx,vy,vz,virtual (2D: x,y,u,v,virtual); every node, true nodes first.
void write_nodes_csv(const std::filesystem::path& path, const Result& r);

// cells.csv: n0..n3,volume,xi_*,gradu_*,curlv_*,h_* (2D: n0..n2,area,…). Only true cells unless
// all_cells (cells touching a virtual node are padding, not specimen).
void write_cells_csv(const std::filesystem::path& path, const Result& r, bool all_cells);

// ParaView pair `xdmf` + the .h5 next to it (grid "mesh"): the same cells as cells.csv
// (tetrahedra; 2D: triangles at z = 0) on all nodes. Point arrays u, v (2D: psi), virtual (0/1);
// cell arrays xi, grad_u, curl_v, h (3-vectors, z = 0 in 2D), volume (2D: area), true_cell (0/1).
void write_paraview(const std::filesystem::path& xdmf, const Result& r, bool all_cells);

// Counts, norms, orthogonality, energy gap, mesh quality, solver reports and timings.
Json summary_json(const Result& r);

}  // namespace gh::hhd
