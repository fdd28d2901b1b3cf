#include "scenario/run_checkpoint.hpp"

#include "core/archive.hpp"
#include "core/error.hpp"
#include "dem/checkpoint.hpp"

namespace gh::scenario {

namespace {

constexpr const char* kCheckpointKind = "grainhodge-checkpoint";
// Version 2: a phase flag after the run's identity, so checkpoints are written during consolidation.
// Version 3: one section per part (progress, shear reference, time series, snapshot schedule).
constexpr std::uint64_t kCheckpointVersion = 3;

}  // namespace

void put_settings(ArchiveWriter& w, const std::vector<std::pair<std::string, std::string>>& settings) {
  w.put(static_cast<std::uint64_t>(settings.size()));
  for (const auto& [key, value] : settings) {
    w.put(key);
    w.put(value);
  }
}

void check_settings(const std::filesystem::path& path, ArchiveReader& r, const std::vector<std::pair<std::string, std::string>>& settings) {
  const std::uint64_t count = r.get_uint64();
  if (count > r.remaining()) r.fail(r.offset(), "bad settings count");
  std::vector<std::pair<std::string, std::string>> stored;
  for (std::uint64_t k = 0; k < count; ++k) {
    std::string key = r.get_string();
    stored.emplace_back(std::move(key), r.get_string());
  }
  for (const auto& [key, value] : settings) {
    std::string before = "(not set)";
    for (const auto& [k, v] : stored)
      if (k == key) before = v;
    if (before != value)
      throw InputError(path.string() + ": the run was started with " + key + " = " + before + "; the scenario now gives " + value +
                       ". --resume continues a run with the settings it started with: restore them, or start a new run");
  }
}

void write_run_checkpoint(const std::filesystem::path& path, const RunState& s, const dem::Engine& engine,
                          const LateralBoundary& boundary, const ShearOutputs& outputs) {
  ArchiveWriter w;
  w.put_tag("run");
  w.put(s.spheres);
  w.put(s.strain_rate);
  put_settings(w, s.settings);
  w.put(static_cast<std::int64_t>(s.stage));
  dem::save_engine(engine, w);
  boundary.save(w);
  w.put_tag("progress");
  w.put(s.stage_steps);
  w.put(s.consolidation_steps);
  w.put(s.earlier_seconds);
  if (s.stage == Stage::shearing) {
    w.put_tag("shear");
    for (double v : {s.h0, s.t0, s.reference.volume, s.reference.plate_speed}) w.put(v);
    w.put(s.step0);
    w.put(s.snapshots);
    outputs.series.save(w);
    outputs.schedule.save(w);
    w.put(outputs.paraview.has_value());
    if (outputs.paraview) outputs.paraview->save(w);
  }
  write_archive_file(path, kCheckpointKind, kCheckpointVersion, w);
}

dem::Engine read_run_checkpoint(const std::filesystem::path& path, RunState& s, LateralBoundary& boundary,
                                ShearOutputs& outputs, const std::filesystem::path& snapshot_dir, int threads) {
  if (!std::filesystem::is_regular_file(path))
    throw InputError("--resume: no checkpoint '" + path.string() + "' (a run writes one when shearing starts)");
  ArchiveReader r = read_archive_file(path, kCheckpointKind, kCheckpointVersion);
  r.expect_tag("run");
  const std::uint64_t spheres = r.get_uint64();
  const double rate = r.get_double();
  if (spheres != s.spheres || rate != s.strain_rate)
    throw InputError(path.string() + ": written by a run of another scenario (" + std::to_string(spheres) + " spheres at " +
                     std::to_string(rate) + " 1/s; this one: " + std::to_string(s.spheres) + " at " +
                     std::to_string(s.strain_rate) + " 1/s)");
  check_settings(path, r, s.settings);
  const std::int64_t stage = r.get_int64();
  if (stage < 0 || stage > 2) r.fail(r.offset(), "run: bad stage");
  s.stage = static_cast<Stage>(stage);
  dem::Engine engine = dem::load_engine(r, threads);
  boundary.load(r);
  r.expect_tag("progress");
  s.stage_steps = r.get_int64();
  s.consolidation_steps = r.get_int64();
  s.earlier_seconds = r.get_double();
  if (s.stage == Stage::shearing) {
    r.expect_tag("shear");
    for (double* v : {&s.h0, &s.t0, &s.reference.volume, &s.reference.plate_speed}) *v = r.get_double();
    s.step0 = r.get_int64();
    s.snapshots = r.get_uint64();
    outputs.series.load(r);
    outputs.schedule.load(r);
    outputs.paraview.reset();
    if (r.get_bool()) {
      outputs.paraview.emplace(snapshot_dir);
      outputs.paraview->load(r);
    }
  }
  r.expect_end();
  return engine;
}

}  // namespace gh::scenario
