#pragma once
// The analysis stage for a whole run directory (`grainhodge analyze`): cell maps of every snapshot,
// the shear zone at every snapshot, coordination numbers and the precursor table.
//
// Inputs: RUN_DIR/snapshots/eps_*.csv or u_*.csv (required), RUN_DIR/vortices/<label>/extrema.csv (optional per
// snapshot). Outputs under out_dir: maps/<label>_{rotation,void_ratio,coordination,
// coordination_no_rattlers}.csv (x,y,value; rotation in degrees), shear_zone.csv, coordination.csv,
// precursor.csv and summary.json (formats in docs/analysis.md).
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "analysis/precursor.hpp"
#include "analysis/shear_zone.hpp"
#include "core/json.hpp"

namespace gh::analysis {

struct AnalysisOptions {
  std::optional<double> d50;              // m; default: mass-median diameter of the first snapshot
  std::optional<double> cell_size;        // m; default 5·d50
  std::optional<double> cell_step;        // m; default d50
  std::optional<double> slice_thickness;  // m; default 5·d50
  std::optional<double> slice_centre;     // m; default mid-depth of each snapshot's box
  bool clip_to_material = true;           // cells outside the grains' envelope left undefined (cell_maps.hpp)
  std::filesystem::path vortices_dir;     // <label>/extrema.csv below it; empty: RUN_DIR/vortices
  bool right_vortices = true;             // which extrema count as vortex centres in the precursor
  bool left_vortices = true;
  double vortex_kernel_cells = 0.5;       // density kernel σ in cell sizes
  ShearZoneOptions zone;
  MatchCriteria match;
  // A band found in a map narrower than this many cells (along x or y) is reported but flagged as
  // not supported by the specimen: a strip fit on a few cells finds "a band" in any field.
  int min_cells_across = 10;
  // Also write the Delaunay cells' strain of every snapshot for ParaView (strain/<label>.xdmf; about
  // 0.7 kB per sphere and snapshot). The strain maps are written either way.
  bool strain_mesh = false;
  std::function<void(const std::string&)> progress;  // one line per snapshot; may be empty
};

// Runs the stage and returns the summary that is also written to out_dir/summary.json.
// InputError naming the file for missing or corrupt inputs.
Json analyze_run(const std::filesystem::path& run_dir, const std::filesystem::path& out_dir,
                 const AnalysisOptions& options);

}  // namespace gh::analysis
