#pragma once
// Files written by `grainhodge hhd`: nodes.csv, cells.csv, summary.json and a ParaView mesh file
// (VTK XML unstructured grid, raw appended binary).
#include <filesystem>

#include "core/json.hpp"
#include "hhd/decompose.hpp"

namespace gh::hhd {

// nodes.csv: x,y,z,u,vx,vy,vz,virtual (2D: x,y,u,v,virtual); every node, true nodes first.
void write_nodes_csv(const std::filesystem::path& path, const Result& r);

// cells.csv: n0..n3,volume,xi_*,gradu_*,curlv_*,h_* (2D: n0..n2,area,…). Only true cells unless
// all_cells (cells touching a virtual node are padding, not specimen).
void write_cells_csv(const std::filesystem::path& path, const Result& r, bool all_cells);

// mesh.vtu with the same cells as cells.csv and all nodes; point data u, v, virtual; cell data
// xi, grad_u, curl_v, h, volume.
void write_vtu(const std::filesystem::path& path, const Result& r, bool all_cells);

// Counts, norms, orthogonality, energy gap, mesh quality, solver reports and timings.
Json summary_json(const Result& r);

}  // namespace gh::hhd
