#pragma once
// A plain CSV of spheres with ids (grain tracking from tomography, other codes' exports; docs/import.md):
// a header naming the columns id, x, y, z and r or diameter [m], optionally vx vy vz [m/s] and
// wx wy wz [rad/s], in any order, other columns ignored; `#` comment lines before the header may
// give the box (`# box x0 y0 z0 x1 y1 z1`, io/snapshot_format.hpp; otherwise the spheres' bounding
// box) and the timestep (`# timestep N`). One frame per file, spheres matched between files by id.
#include <filesystem>
#include <string>
#include <string_view>

#include "specimen/lammps_dump.hpp"

namespace gh::specimen {

// InputError naming the source and line for: a missing column (id, x, y, z, r or diameter), both r
// and diameter, ids that are not integers or appear twice, non-positive radii, non-numeric or
// non-finite values, a malformed box or timestep line, no sphere.
DumpFrame parse_id_csv(std::string_view text, const std::string& source);
DumpFrame read_id_csv(const std::filesystem::path& path);

}  // namespace gh::specimen
