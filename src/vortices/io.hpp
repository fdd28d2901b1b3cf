#pragma once
// Files of the vortex stage: the HHD's output that it reads, and the tables and ParaView files that it
// writes (formats in docs/vortices.md).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "io/xdmf.hpp"
#include "vortices/lines.hpp"
#include "vortices/sampling.hpp"

namespace gh::vortices {

// The potential whose extrema are vortex centres, on the HHD's mesh.
//   3D: points 3 × N, cells 4 × T (tetrahedra), potential = v_z (nodes.csv column `vz`).
//   2D: points 2 × N, cells 3 × T (triangles),  potential = v (the scalar stream function).
struct PotentialField {
  int dim = 3;
  Eigen::MatrixXd points;
  Eigen::MatrixXi cells;
  Eigen::VectorXd potential;
  Mask is_virtual;
  // The null model's surrogate potentials (HHD_DIR/null.csv, from `grainhodge hhd --null N`):
  // S × N, NaN at nodes the file does not list; empty without surrogates.
  Eigen::MatrixXd null_potential;
  // The solenoidal displacement's in-plane components per cell (cells.csv curlv_x, curlv_y) and the
  // cell volumes (2D areas), for the gauge-free check (vortices/rotation.hpp); empty when cells.csv
  // has no such columns.
  Eigen::Matrix2Xd cell_curl;
  Eigen::VectorXd cell_volume;
};

// Reads HHD_DIR/nodes.csv, HHD_DIR/cells.csv and, when it exists, HHD_DIR/null.csv (3D header x,y,z,u,vx,vy,vz,virtual; 2D x,y,u,v,virtual) and HHD_DIR/cells.csv
// (3D n0,n1,n2,n3,volume,…; 2D n0,n1,n2,area,…). The dimension comes from nodes.csv (`vz` → 3D,
// `v` → 2D). InputError naming the file (and line) for a missing file or column, node indices that are
// not integers or out of range, `virtual` not 0/1, or a file without rows.
// Without cells.csv (`hhd` writes it only with --cells-csv) the cells and their curl_v and
// volume come from HHD_DIR/mesh.h5, the ParaView file, which holds the same cells.
PotentialField read_hhd_potential(const std::filesystem::path& hhd_dir);
// The nodes alone (nodes.csv's text), and the cells added from a mesh.h5.
PotentialField parse_hhd_nodes(std::string_view nodes_text, const std::string& nodes_source);
void read_mesh_cells(PotentialField& field, const std::filesystem::path& mesh_h5);
// The same from the two files' text; the sources name them in errors.
PotentialField parse_hhd_potential(std::string_view nodes_text, const std::string& nodes_source,
                                   std::string_view cells_text, const std::string& cells_source);
// null.csv (header node,s0,…,s<S−1>; node an integer in [0, node_count), each node once, values
// finite) as S × node_count with NaN at unlisted nodes. InputError naming the file and line.
Eigen::MatrixXd parse_null_potential(std::string_view text, const std::string& source, Eigen::Index node_count);

// One row of extrema.csv.
struct ExtremumRecord {
  double section_z = 0;
  Extremum extremum;  // only x, y, value, kind and persistence are stored
};

// extrema.csv: header `section_z,x,y,value,kind,persistence,diameter,circulation`, kind = `right` |
// `left`; diameter [m] and circulation (vortices/size.hpp) are `nan` where the size was not resolved.
std::string extrema_csv(const std::vector<SectionExtrema>& sections);
// Strict reader for extrema.csv text (comment lines '#' and blank lines skipped; columns in this
// order; numbers finite, but diameter and circulation may be `nan`); the six-column header of
// earlier versions (without diameter and circulation) is read too. InputError naming `source` and
// the line.
std::vector<ExtremumRecord> parse_extrema_csv(std::string_view text, const std::string& source);

// lines.csv: header `line_id,kind,x,y,z`, one row per point, points of a line consecutive in
// increasing z, line_id counting from 0.
std::string lines_csv(const std::vector<VortexLine>& lines);

// maps/section_<z>.csv: header `x,y,<value_name>`, the valid (unmasked) grid points only.
std::string map_csv(const GridMap& map, std::string_view value_name);

// ParaView grids (written as XDMF + HDF5 by write_vortex_outputs, io/xdmf.hpp):
// a map as a one-layer image at its depth z, point arrays `<value_name>` (NaN where masked) and
// `valid` (0/1, for thresholding);
xdmf::Grid map_grid(const GridMap& map, std::string_view value_name);
// the lines as polylines, cell arrays line_id and handedness (+1 right, −1 left);
xdmf::Grid lines_grid(const std::vector<VortexLine>& lines);
// the extrema as points at (x, y, section_z), point arrays value, persistence, handedness.
xdmf::Grid extrema_grid(const std::vector<SectionExtrema>& sections);

// File name of a section's map without extension: "section_<z>", z in metres, shortest exact text.
std::string section_file_stem(double z);

}  // namespace gh::vortices
