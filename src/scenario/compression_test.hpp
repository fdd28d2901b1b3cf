#pragma once
// The compression test driver (docs/scenario.md):
//   1. specimen from a packing; walls at its '# box' (or the sub-box cut);
//   2. isotropic consolidation: every wall servo-controlled to σc until all wall stresses are
//      within the tolerance and the unbalanced force ratio is small;
//   3. shearing: bottom plate fixed, top plate down at v = ε̇·h0, z walls fixed (plane strain) or
//      kept at σc (triaxial), lateral boundary at σc; displacements, rotations, energies and time
//      counted from the start of shearing (ε1 = 0);
//   4. outputs at every interval: timeseries.csv, snapshots/eps_<ε1>.csv, and the ParaView series
//      snapshots/particles.xdmf, walls.xdmf (+ eps_<ε1>.h5).
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>

#include "core/guards.hpp"
#include "core/output_dir.hpp"
#include "dem/engine.hpp"
#include "scenario/scenario.hpp"

namespace gh::scenario {

struct RunOptions {
  bool quiet = false;  // no progress lines on stderr
  int threads = 0;     // OpenMP threads of the engine (0: OpenMP's default)
  // Stops the run early after this many shearing steps (0: run to the final strain); for tests.
  std::int64_t max_steps = 0;
  // Stops during consolidation after this many consolidation steps, writing a checkpoint and
  // throwing RuntimeFailure as a stop signal would (0: never); for tests.
  std::int64_t max_consolidation_steps = 0;
  // Continue from `out`/checkpoint.bin (written by a run of the same scenario) instead of starting.
  bool resume = false;
  // Plausibility and memory limits of the checks before the run (scenario/preflight.hpp).
  GuardLimits limits = {};
  // Under mpiexec: the run split into one domain per rank of MPI_COMM_WORLD (scenario/ranked_engine.hpp;
  // MPI initialised by the caller, every rank calling with the same scenario; the passive wall test too). Every rank runs the
  // driver and takes the same decisions; rank 0 writes the files. Results are those of one
  // process to the last bit (docs/physics.md, "Threads, ranks and reproducibility").
  bool mpi = false;
};

struct RunSummary {
  std::size_t spheres = 0;
  double d50 = 0.0;              // mass-median diameter [m]
  // Void ratio of the specimen between its initial walls (the packing's '# box' or the cut), as
  // the generator measures e0; the time series' void_ratio is measured inside the current
  // boundary (with a membrane: inside its mean surface, which lies within the outer grains).
  double initial_void_ratio = 0.0;
  double time_step = 0.0;        // [s]
  double strain_rate = 0.0;      // ε̇ of the top plate [1/s]
  double inertial_number = 0.0;  // nominal I = ε̇·d50·sqrt(ρ/σc)
  double plate_speed = 0.0;      // [m/s]
  std::int64_t consolidation_steps = 0, shear_steps = 0;
  double final_strain = 0.0;
  double peak_phi_deg = 0.0, peak_eps1 = 0.0;
  double sigma1_at_start = 0.0;  // σ1 at ε1 = 0 [Pa]
  // Largest |σ3/σc − 1| over the timeseries rows after ε1 = 0.1 % (and σ2 in triaxial).
  double max_lateral_error = 0.0;
  double wall_seconds = 0.0;
  std::size_t snapshots = 0;
};

// Runs the test, writing into `out` (created if needed; existing files are overwritten).
// InputError for an invalid scenario or packing (before anything is written), RuntimeFailure if
// consolidation does not converge or a sphere leaves the specimen; Stopped (a RuntimeFailure) after
// SIGINT/SIGTERM, with the checkpoint written.
RunSummary run_compression(const Scenario& scenario, const std::filesystem::path& out, const RunOptions& options = {});

// Claims `out` for a compression run before its work begins (core/output_dir.hpp: writable,
// locked, empty unless `resume` or `force`; `what` and `hint` word the refusal). A new run's folder
// loses an earlier run's outputs (summary.json, timeseries.csv, checkpoint.bin, snapshots/: a run
// is finished when it writes its own summary, and stale snapshots would mix with the new) and records the scenario
// file, when there is one, in run.json, so that a later `grainhodge run --resume OUT` finds it.
OutputDir claim_run_folder(const std::filesystem::path& out, bool resume, bool force, const std::filesystem::path& scenario_file,
                           const std::string& what, const std::string& hint);

class Driver;  // compression_test.cpp: the stage machine

// The same test as an object that runs in pieces (the Python module's CompressionTest): run(a)
// then run(b) does exactly the steps one run(b) does, so the outputs are the same to the last bit
// as run_compression's. The files are written into `out` as the test goes, as by run_compression.
class CompressionTest {
 public:
  // Validates the scenario, reads the specimen, builds walls, boundary and engine (InputError
  // before anything is written); with options.resume restores out/checkpoint.bin. Nothing is run.
  CompressionTest(Scenario scenario, std::filesystem::path out, RunOptions options = {});
  ~CompressionTest();
  CompressionTest(CompressionTest&&) noexcept;
  CompressionTest(const CompressionTest&) = delete;
  CompressionTest& operator=(const CompressionTest&) = delete;

  // Runs (consolidating first, if that is not done) until ε1 ≥ until_strain or the final strain,
  // calling `on_row` after every time series row (every output.interval_strain of ε1, and ε1 = 0);
  // returns the summary so far (summary.json is written when the final strain is reached). SIGINT/SIGTERM during the call stop it at
  // the next step with a checkpoint written (Stopped); exceptions thrown by on_row pass through.
  RunSummary run(double until_strain, const std::function<void()>& on_row = {});

  bool finished() const;   // the final strain is reached
  double strain() const;   // ε1 now (0 before shearing)
  const dem::Engine& engine() const;
  const std::string& time_series_csv() const;  // timeseries.csv's text so far
  const Scenario& scenario() const { return *scenario_; }
  const std::filesystem::path& out() const { return out_; }
  void write_checkpoint();  // out/checkpoint.bin now (run(..., resume) continues from it)

 private:
  std::unique_ptr<Scenario> scenario_;  // the driver refers to it: its address must not change
  std::filesystem::path out_;
  RunOptions options_;
  std::unique_ptr<Driver> driver_;
};

// Mass-median diameter: the diameter below which half of the solid volume lies [m].
double mass_median_diameter(const Eigen::VectorXd& radius);

// Loading strain rate from the scenario: the given ε̇, or the one of the given (or default 1e-3)
// inertial number I: ε̇ = I / (d50·sqrt(ρ/σc)).
double loading_strain_rate(const LoadingSpec& l, double d50, double density);

}  // namespace gh::scenario
