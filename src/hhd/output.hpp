#pragma once
// Files written by `grainhodge hhd`: nodes.csv, cells.csv, summary.json and the ParaView pair
// mesh.xdmf + mesh.h5 (io/xdmf.hpp).
#include <filesystem>

#include "core/json.hpp"
#include "hhd/decompose.hpp"
#include "io/hhd_tables.hpp"

namespace gh::hhd {

// Which cells cells.csv and the ParaView mesh hold: the true cells (no virtual node; the default),
// the specimen cells (at least one true node: all that the vortex stage samples, since cells of
// virtual nodes alone are masked there) or all cells (the whole padding).
enum class CellSelection { true_cells, specimen, all };

// nodes.csv: x,y,z,u,vx,vy,vz,virtual (2D: x,y,u,v,virtual); every node, true nodes first.
void write_nodes_csv(const std::filesystem::path& path, const Result& r);

// cells.csv: n0..n3,volume,xi_*,gradu_*,curlv_*,h_* (2D: n0..n2,area,…), the selected cells.
void write_cells_csv(const std::filesystem::path& path, const Result& r, CellSelection cells);

// null.csv (with surrogates): header `node,s0,…,s<N−1>`, the out-of-plane potential (3D v_z, 2D ψ)
// of each surrogate of the null model at every node of the selected cells, in node order.
void write_null_csv(const std::filesystem::path& path, const Result& r, CellSelection cells);

// ParaView pair `xdmf` + the .h5 next to it (grid "mesh"): the same cells as cells.csv
// (tetrahedra; 2D: triangles at z = 0) on all nodes. Point arrays u, v (2D: psi), virtual (0/1);
// cell arrays xi, grad_u, curl_v, h (3-vectors, z = 0 in 2D), volume (2D: area), true_cell (0/1).
void write_paraview(const std::filesystem::path& xdmf, const Result& r, CellSelection cells);

// What the vortex stage reads back from these files, without the files: the nodes, the selected
// cells with their curl and measure, and the surrogates' potentials at those cells' nodes (NaN
// elsewhere), exactly as io::read_hhd_potential returns them for a folder written with `cells`.
io::HhdPotential potential_field(const Result& r, CellSelection cells);

// Counts, norms, orthogonality, energy gap, mesh quality, solver reports and timings.
Json summary_json(const Result& r);

}  // namespace gh::hhd
