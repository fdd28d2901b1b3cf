#pragma once
// The vortex stage's tables (formats in docs/vortices.md), one writer and one reader each: the
// vortex stage writes them (vortices/pipeline.cpp), `vortices --compare` and the analysis stage's
// precursor read extrema.csv back, tests and the ParaView check read lines.csv.
//
//   extrema.csv  section_z,x,y,value,kind,persistence,diameter,circulation
//                one row per vortex centre; kind `right` | `left`; diameter [m] and circulation
//                (vortices/size.hpp) `nan` where the size was not resolved
//   lines.csv    line_id,kind,x,y,z
//                one row per point; a line's points consecutive in increasing z, line_id from 0
#include <Eigen/Core>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace gh::io {

// A vortex's sense: right-handed at a minimum of the potential v_z, left-handed at a maximum
// (vortices/extrema.hpp has the sign convention).
enum class Handedness { right, left };

// "right" or "left", as the tables write it.
std::string_view handedness_name(Handedness h);
// Inverse of handedness_name; InputError for any other text.
Handedness parse_handedness(std::string_view text);
// +1 right, −1 left (the ParaView files' `handedness` arrays).
inline int handedness_sign(Handedness h) { return h == Handedness::right ? 1 : -1; }

// One row of extrema.csv.
struct ExtremumRow {
  double section_z = 0, x = 0, y = 0;
  double value = 0;  // the potential at the centre
  Handedness kind = Handedness::right;
  double persistence = 0;
  double diameter = std::numeric_limits<double>::quiet_NaN();
  double circulation = std::numeric_limits<double>::quiet_NaN();
};

std::string extrema_csv(const std::vector<ExtremumRow>& rows);
// Strict reader of extrema.csv text (comment lines '#' and blank lines skipped; the columns in this
// order; numbers finite, but diameter and circulation may be `nan`); the six-column header of
// earlier versions (without diameter and circulation) is read too. InputError naming `source` and
// the line.
std::vector<ExtremumRow> parse_extrema_csv(std::string_view text, const std::string& source);

// One vortex line: a sense and its points, one per section, in increasing z.
struct VortexLine {
  Handedness kind = Handedness::right;
  std::vector<Eigen::Vector3d> points;
};

std::string lines_csv(const std::vector<VortexLine>& lines);
// Strict reader of lines.csv text: the header, line ids 0, 1, 2, … each in one run of rows, one
// kind per line, finite coordinates, z increasing along a line. InputError naming `source` and the
// line.
std::vector<VortexLine> parse_lines_csv(std::string_view text, const std::string& source);

}  // namespace gh::io
