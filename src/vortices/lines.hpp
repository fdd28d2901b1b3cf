#pragma once
// 3D vortex lines: extrema of the same kind on consecutive sections linked into polylines (the
// paper's Fig. 4).
//
// Linking rule (docs/vortices.md): sections are visited in order of increasing z. Every line still
// open ends on the previous section. All pairs (open line end, extremum of the same kind on the
// current section) whose in-plane distance is at most `max_distance` are taken in order of increasing
// distance (ties: lower line id, then the more persistent extremum), and a pair is accepted when
// neither its line nor its extremum is already used: a greedy nearest-neighbour matching in which each
// extremum extends at most one line and each line takes at most one extremum per section. Unmatched
// extrema start new lines; a line that finds no partner on a section is closed (no gaps bridged).
// Lines with fewer than `min_points` points are dropped.
#include <Eigen/Core>
#include <vector>

#include "vortices/extrema.hpp"

namespace gh::vortices {

struct SectionExtrema {
  double z = 0;
  std::vector<Extremum> extrema;
};

// A sense and its points, one per section, in increasing z (the row type of lines.csv).
using io::VortexLine;

// `sections` in any order (they are visited by increasing z); InputError if max_distance < 0 or two
// sections share a depth.
std::vector<VortexLine> link_vortex_lines(const std::vector<SectionExtrema>& sections, double max_distance,
                                          std::size_t min_points = 2);

}  // namespace gh::vortices
