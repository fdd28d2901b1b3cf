#pragma once
// The `vortices` stage as one call: sections → maps → persistent extrema → lines → counts, and the
// writing of its output directory. `grainhodge vortices` is a thin wrapper around these two functions.
#include <filesystem>
#include <string>
#include <vector>

#include "core/json.hpp"
#include "vortices/calibration.hpp"
#include "vortices/io.hpp"
#include "vortices/rotation.hpp"

namespace gh::vortices {

// How the persistence threshold of a section is set: from the null model's surrogates
// (vortices/calibration.hpp; needs PotentialField::null_potential), as a fraction of the section's
// range, or automatically (the surrogates when the field has them, else the range).
enum class ThresholdMode { automatic, null, range };

struct VortexOptions {
  // Which sections get maps and extrema: `depths` if not empty, else `section_count` evenly spaced
  // ones if > 0, else the paper's three (front side, mid-depth, rear side). Ignored in 2D.
  std::vector<double> depths;
  int section_count = 0;
  // Grid spacing in metres; 0: half the median nearest-neighbour distance of the true nodes (≈ d50/2
  // for a packing of touching grains).
  double spacing = 0;
  // Distance of the front and rear sections (and of the first and last line section) from the true
  // nodes' extreme z; < 0: one grid spacing. Ignored for explicit depths.
  double face_inset = -1;
  ThresholdMode threshold = ThresholdMode::automatic;
  // Persistence threshold as a fraction of each section's value range (ThresholdMode::range).
  double persistence = kDefaultPersistenceFraction;
  // False-vortex budget α per section that sets each section's threshold (null mode; calibration.hpp).
  double null_false = kDefaultFalseVortices;
  // Largest radius of the swirl profile that measures a vortex's size (vortices/size.hpp) [m];
  // 0: 16·spacing (≈ 8·d50, so diameters up to ≈ 14·d50 are resolved).
  double size_radius = 0;
  // Sections used to trace 3D vortex lines (evenly spaced through the depth); 0: one per 2·spacing
  // (≈ one per grain diameter), at least 2; 1 or less than 0 is an InputError. Ignored in 2D.
  int line_sections = 0;
  // Largest in-plane distance between linked extrema on consecutive line sections; 0: the line
  // sections' spacing plus 4·spacing (≈ Δz + 2·d50: the P1 extremum of a straight tube jitters by
  // about one mesh spacing ≈ d50 from section to section, so two ends can be up to ~2·d50 apart).
  double link_distance = 0;
};

struct VortexAnalysis {
  int dim = 3;
  // Parameters actually used (defaults resolved).
  double spacing = 0, face_inset = 0, link_distance = 0, persistence = 0, size_radius = 0;
  std::string spacing_source;  // "given" or "median nearest neighbour / 2"
  bool calibrated = false;     // thresholds from the null model (else persistence × range)
  double null_false = 0;
  std::vector<double> thresholds;     // the absolute threshold of each reported section
  std::vector<NullThreshold> null;    // calibrated: the null statistics of each reported section
  // Gauge-free check (vortices/rotation.hpp), when the field has the cells' curl: per reported
  // section, the check of each extremum (same order) and the section's rotation-dominated fraction.
  std::vector<std::vector<CoreCheck>> core_checks;
  std::vector<double> rotation_dominated;
  std::vector<GridMap> maps;               // the reported sections (2D: the one plane)
  std::vector<SectionExtrema> sections;    // their persistent extrema, same order as maps
  std::vector<Eigen::Index> plain_counts;  // their count of all strict neighbourhood extrema
  std::vector<double> line_depths;         // 3D only
  std::vector<VortexLine> lines;           // 3D only
};

// Runs the analysis on a potential field. InputError for inconsistent options (non-positive spacing,
// persistence < 0, fewer than 2 line sections, an explicit depth outside the true nodes' z-range).
VortexAnalysis analyse_vortices(const PotentialField& field, const VortexOptions& options);

// Counts per section and kind and the resolved parameters, as written to summary.json.
Json vortex_summary(const VortexAnalysis& analysis);

// Writes extrema.csv, lines.csv, maps/section_<z>.csv, summary.json (with `extra` merged in at the
// top level) and the ParaView pairs (.xdmf + .h5) maps (every section a block named section_<z>),
// lines and extrema into `out_dir`, creating it if needed.
void write_vortex_outputs(const std::filesystem::path& out_dir, const VortexAnalysis& analysis, const Json& extra = {});

}  // namespace gh::vortices
