#pragma once
// checkpoint.bin of a compression test (docs/checkpoint.md): what a stopped run needs to continue
// exactly as it would have. One codec for the whole file; each part writes its own section:
//   "run"            the run's identity (spheres, strain rate) and its stage
//   engine           dem/checkpoint.hpp (spheres, contacts, walls, material, counters)
//   boundary         the lateral boundary's controller (LateralBoundary::save)
//   "progress"       the driver's counters (RunState)
//   while shearing:  "shear" (the shearing reference), the time series (TimeSeries::save), the
//                    snapshot schedule (SnapshotSchedule::save) and the ParaView series' steps.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/archive.hpp"
#include "dem/engine.hpp"
#include "scenario/lateral_boundary.hpp"
#include "scenario/output.hpp"
#include "scenario/snapshot_schedule.hpp"
#include "scenario/timeseries.hpp"

namespace gh::scenario {

// The stages of a compression test, in order (docs/scenario.md): consolidation with a
// frictionless material (when consolidation.frictionless), consolidation with the test material,
// shearing.
enum class Stage : std::int64_t { consolidation_frictionless = 0, consolidation = 1, shearing = 2 };

// The driver's own state.
struct RunState {
  std::uint64_t spheres = 0;  // the run's identity: a checkpoint of another scenario is refused
  double strain_rate = 0;     // [1/s]
  std::vector<std::pair<std::string, std::string>> settings;  // fixed_settings() of the scenario
  Stage stage = Stage::consolidation_frictionless;
  std::int64_t stage_steps = 0;          // steps done in the current consolidation stage
  std::int64_t consolidation_steps = 0;  // all consolidation steps
  double earlier_seconds = 0;            // wall time of the runs this one continues
  // From the start of shearing (ε1 = 0) on:
  double h0 = 0;               // specimen height at ε1 = 0 [m]
  double t0 = 0;               // engine time at ε1 = 0 [s]
  std::int64_t step0 = 0;      // engine step at ε1 = 0
  std::uint64_t snapshots = 0;  // written so far
  ShearReference reference;
};

// The outputs of the shearing stage whose state a checkpoint carries.
struct ShearOutputs {
  TimeSeries series;
  SnapshotSchedule schedule;
  std::optional<ParaviewSeries> paraview;  // snapshots/*.xdmf, from the first snapshot on
};

// The settings a resumed run must keep (fixed_settings() of its scenario), as the checkpoints of
// every test store them, and their check on --resume: InputError naming the first key whose value
// differs from the stored one (read from `r`, a checkpoint of `path`).
void put_settings(ArchiveWriter& w, const std::vector<std::pair<std::string, std::string>>& settings);
void check_settings(const std::filesystem::path& path, ArchiveReader& r, const std::vector<std::pair<std::string, std::string>>& settings);

// Writes `path` atomically (the previous checkpoint stays until the new one is complete).
// `outputs` is read only while shearing.
void write_run_checkpoint(const std::filesystem::path& path, const RunState& state, const dem::Engine& engine,
                          const LateralBoundary& boundary, const ShearOutputs& outputs);

// Reads `path` into `state` (whose spheres, strain_rate and settings are the resuming scenario's:
// InputError if the checkpoint's differ), `boundary` and, while shearing, `outputs` (its ParaView series in
// `snapshot_dir`); returns the engine, on `threads` OpenMP threads (0: the stored count).
// InputError if there is none, or it is corrupt or of another version (ArchiveReader::fail).
dem::Engine read_run_checkpoint(const std::filesystem::path& path, RunState& state, LateralBoundary& boundary,
                                ShearOutputs& outputs, const std::filesystem::path& snapshot_dir, int threads);

}  // namespace gh::scenario
