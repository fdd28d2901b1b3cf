#pragma once
// Files of the vortex stage: its section maps and ParaView files, and the rows of its extrema.csv
// (formats in docs/vortices.md; the tables' writers and readers in io/vortex_tables.hpp, the HHD's
// files it reads in io/hhd_tables.hpp).
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "io/hhd_tables.hpp"
#include "io/vortex_tables.hpp"
#include "io/xdmf.hpp"
#include "vortices/lines.hpp"
#include "vortices/sampling.hpp"

namespace gh::vortices {

// The potential whose extrema are vortex centres, on the HHD's mesh, as read from the HHD's files
// (io/hhd_tables.hpp: read_hhd_potential, and the parsers the tests and fuzzers drive).
using PotentialField = io::HhdPotential;

// The rows of extrema.csv (io/vortex_tables.hpp, which also writes and reads lines.csv), section by
// section in the given order.
std::vector<io::ExtremumRow> extremum_rows(const std::vector<SectionExtrema>& sections);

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
