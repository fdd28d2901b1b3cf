#pragma once
// YADE's text export of spheres (`yade.export.text`, `export.textExt`): the first line
// `#format x_y_z_r` (or `x_y_z_r_matId`, `x_y_z_r_attrs`, `id_x_y_z_r_matId`), further `#` comment
// lines, then one sphere per line, whitespace-separated, in m. One frame per file; spheres are
// identified by their line order (the body order YADE exports them in), or by the `id` column of
// `id_x_y_z_r_matId`. The box is the spheres' bounding box (the export has no walls).
#include <filesystem>
#include <string>
#include <string_view>

#include "specimen/lammps_dump.hpp"

namespace gh::specimen {

// InputError naming the source and line for an unknown format, a line with another number of
// values than its format has (4, 5, 6; at least 4 for x_y_z_r_attrs),
// non-numeric or non-finite values, non-positive radii, duplicate ids, or no sphere.
DumpFrame parse_yade_text(std::string_view text, const std::string& source);
DumpFrame read_yade_text(const std::filesystem::path& path);

}  // namespace gh::specimen
