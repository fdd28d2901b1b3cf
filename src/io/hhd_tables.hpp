#pragma once
// The HHD stage's files, one writer and one reader each: `grainhodge hhd` writes them
// (hhd/output.cpp picks the cells and nodes), the vortex stage reads them.
//   nodes.csv  x,y,z,u,vx,vy,vz,virtual (3D) | x,y,u,v,virtual (2D): every mesh node
//   cells.csv  n0..n<d>, volume|area, xi_*, gradu_*, curlv_*, h_* (only with `hhd --cells-csv`)
//   null.csv   node,s0,s1,...: the surrogates' potentials on the nodes of the written cells
//   mesh.xdmf + mesh.h5  the same cells for ParaView (written by hhd/output.cpp through
//              io/xdmf.hpp); group /mesh with points, cells, the node arrays u, v (2D: psi),
//              virtual and the cell arrays xi, grad_u, curl_v, h, volume (2D: area), true_cell
// The large tables are formatted in parallel (OpenMP), with the text of gh::CsvWriter.
#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "core/geometry.hpp"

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

// ---- writing -------------------------------------------------------------------------------

// nodes.csv: one row per node (points dim × N, u N, v 3 × N in 3D, 1 × N in 2D).
void write_nodes_csv(const std::filesystem::path& path, const Eigen::MatrixXd& points, const Eigen::VectorXd& u,
                     const Eigen::MatrixXd& v, const Mask& is_virtual);

// cells.csv: the cells `which` of `cells` ((dim+1) × T node indices), their measure and the four
// cell fields xi, grad_u, curl_v, h (each dim × T).
void write_cells_csv(const std::filesystem::path& path, const Eigen::MatrixXi& cells, const std::vector<Eigen::Index>& which,
                     const Eigen::VectorXd& measure, const std::array<const Eigen::MatrixXd*, 4>& fields);

// null.csv: the surrogates' potentials (S × N) at the nodes `which`, in the given order.
void write_null_csv(const std::filesystem::path& path, const std::vector<Eigen::Index>& which,
                    const Eigen::MatrixXd& potentials);

// ---- reading -------------------------------------------------------------------------------

// What the vortex stage needs of the HHD: the out-of-plane potential on the mesh.
//   3D: points 3 × N, cells 4 × T (tetrahedra), potential = v_z (nodes.csv column `vz`).
//   2D: points 2 × N, cells 3 × T (triangles),  potential = v (the scalar stream function).
struct HhdPotential {
  int dim = 3;
  Eigen::MatrixXd points;
  Eigen::MatrixXi cells;
  Eigen::VectorXd potential;
  Mask is_virtual;
  // The null model's surrogate potentials (null.csv, from `grainhodge hhd --null N`): S × N, NaN at
  // nodes the file does not list; empty without surrogates.
  Eigen::MatrixXd null_potential;
  // The solenoidal part's in-plane components per cell (cells.csv curlv_x, curlv_y) and the cell
  // volumes (2D areas), for the vortex stage's gauge-free check; empty when cells.csv has no such
  // columns.
  Eigen::Matrix2Xd cell_curl;
  Eigen::VectorXd cell_volume;
};

// Reads HHD_DIR/nodes.csv, the cells and, when it exists, HHD_DIR/null.csv. The dimension comes
// from nodes.csv (`vz` → 3D, `v` → 2D). The cells come from HHD_DIR/cells.csv when it exists (or
// when mesh.h5 does not), else from HHD_DIR/mesh.h5, which holds the same cells. InputError naming
// the file (and line) for a missing file or column, node indices that are not integers or out of
// range, `virtual` not 0/1, or a file without rows.
HhdPotential read_hhd_potential(const std::filesystem::path& hhd_dir);
// The nodes alone (nodes.csv's text), and the cells added from a mesh.h5.
HhdPotential parse_hhd_nodes(std::string_view nodes_text, const std::string& nodes_source);
void read_mesh_cells(HhdPotential& field, const std::filesystem::path& mesh_h5);
// The nodes and cells from the two files' text; the sources name them in errors.
HhdPotential parse_hhd_potential(std::string_view nodes_text, const std::string& nodes_source,
                                 std::string_view cells_text, const std::string& cells_source);
// null.csv (node an integer in [0, node_count), each node once, values finite) as
// S × node_count with NaN at unlisted nodes. InputError naming the file and line.
Eigen::MatrixXd parse_null_potential(std::string_view text, const std::string& source, Eigen::Index node_count);

}  // namespace gh::io
