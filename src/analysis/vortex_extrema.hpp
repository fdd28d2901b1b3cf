#pragma once
// Reader for the vortex stage's RUN_DIR/vortices/eps_<eps1>/extrema.csv.
//
// Header `section_z,x,y,value,kind,persistence`; `kind` is the text `right` (a minimum of v_z) or
// `left` (a maximum), which the numeric CSV reader in core does not accept, hence this reader.
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace gh::analysis {

enum class Handedness { right, left };

struct VortexExtremum {
  double section_z = 0.0;  // depth of the cross-section, m
  double x = 0.0, y = 0.0;  // m
  double value = 0.0;       // v_z at the extremum
  Handedness kind = Handedness::right;
  double persistence = 0.0;
};

// Strict: comment lines '#' and blank lines are skipped, the header must hold these six columns (any
// order, extra columns ignored), every numeric field finite; InputError naming `source` and the line.
std::vector<VortexExtremum> parse_extrema(std::string_view text, const std::string& source);
std::vector<VortexExtremum> read_extrema(const std::filesystem::path& path);

}  // namespace gh::analysis
