#pragma once
// timeseries.csv of a compression test's shearing stage (docs/scenario.md, "Outputs"): one row every
// output.interval_strain of ε1, with the wall stresses averaged over the steps since the row before,
// and the summary values read off the rows (peak φ, σ1 at ε1 = 0, the lateral stress error).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "core/archive.hpp"
#include "core/csv.hpp"
#include "core/geometry.hpp"
#include "dem/engine.hpp"

namespace gh::scenario {

// The columns; the energy bookkeeping's (output.energy_balance) come last.
std::vector<std::string> timeseries_columns(bool energy_balance);

// Mean sphere–sphere contacts per sphere, with and without rattlers (spheres with < 2
// sphere–sphere contacts; contacts of non-rattlers with rattlers are not counted either).
struct Coordination {
  double all = 0, no_rattlers = 0, rattler_fraction = 0;
};
Coordination coordination(const dem::Engine& e, const std::vector<int>& contacts_per_sphere);

// What the rows are measured against, fixed when shearing starts.
struct ShearReference {
  double volume = 0;        // V0 at ε1 = 0 (εv = (V − V0)/V0) [m³]
  double solid_volume = 0;  // of the grains [m³]
  double plate_speed = 0;   // [m/s]
  double d50 = 0;           // mass-median diameter [m]
  double density = 0;       // grain density [kg/m³]
  double confining_stress = 0;  // σc [Pa]
  bool triaxial = false;        // σ2 is held at σc too
  bool planar = false;          // 2D: σ2 is 0 and the mean stress p = (σ1 + σ3)/2
};

// The state of one row: where the run is and the stresses on the x, y, z faces now [Pa].
struct RowState {
  std::int64_t step = 0;  // shear steps
  double time = 0;        // since ε1 = 0 [s]
  double eps1 = 0;
  Box box;
  Vec3 stress = Vec3::Zero();
};

class TimeSeries {
 public:
  TimeSeries(bool energy_balance, double interval_strain);

  // After every shearing step: the stresses of that step, for the next row's mean.
  void add_step(const Vec3& stress);
  // Whether a row is due at ε1 (every interval_strain, and at the final strain).
  bool due(double eps1, double final_strain) const { return eps1 >= next_row_eps_ || eps1 >= final_strain; }
  // Appends the row at the engine's state: stresses averaged since the row before (the force on a
  // rigid wall touched by a few dozen grains fluctuates step by step; the mean is what a load cell
  // with a finite bandwidth records; the first row takes `now.stress`).
  void add_row(const dem::Engine& engine, const ShearReference& ref, const RowState& now);
  void write(const std::filesystem::path& path) const { csv_.write(path); }
  const std::string& text() const { return csv_.text(); }  // the file's text so far

  double peak_phi_deg() const { return peak_phi_deg_; }
  double peak_eps1() const { return peak_eps1_; }
  double sigma1_at_start() const { return sigma1_at_start_; }
  // Largest |σ3/σc − 1| over the rows after ε1 = 0.1 % (and σ2 in triaxial).
  double max_lateral_error() const { return max_lateral_error_; }

  // For checkpoints: the rows so far and the running values.
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  bool energy_balance_;
  double interval_strain_;
  CsvWriter csv_;
  double next_row_eps_ = 0;
  Vec3 stress_sum_ = Vec3::Zero();  // Σ over steps since the last row of the stress on x, y, z faces [Pa]
  long stress_count_ = 0;
  double peak_phi_deg_ = 0, peak_eps1_ = 0, sigma1_at_start_ = 0, max_lateral_error_ = 0;
};

}  // namespace gh::scenario
