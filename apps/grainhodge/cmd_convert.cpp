// `grainhodge convert FILE --format lammps-dump|yade-text|csv --out SNAPSHOT.csv`: another code's simulation as a
// snapshot of ours (scenario/import.hpp; docs/import.md), for `hhd`, `vortices` and `analyze`.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "core/csv.hpp"
#include "core/error.hpp"
#include "core/output_dir.hpp"
#include "scenario/import.hpp"
#include "specimen/id_csv.hpp"
#include "specimen/lammps_dump.hpp"
#include "specimen/yade_text.hpp"

namespace {

struct ConvertArgs {
  std::string file, format = "lammps-dump", out, reference;
  int frame = -1, reference_frame = -1;  // -1: the last frame; the frame before it
  double velocity_dt = 0;                // > 0: the increment is v·dt of the frame, no reference
};

// The frames of a file: a dump's, or the one frame of a YADE text export.
std::vector<gh::specimen::DumpFrame> read_frames(const std::string& file, const std::string& format) {
  if (format == "yade-text") return {gh::specimen::read_yade_text(file)};
  if (format == "csv") return {gh::specimen::read_id_csv(file)};
  return gh::specimen::read_lammps_dump(file);
}

void convert(const ConvertArgs& a, const gh::cli::Global& global) {
  namespace fs = std::filesystem;
  const bool by_velocity = a.velocity_dt > 0;
  if (by_velocity && (!a.reference.empty() || a.reference_frame >= 0))
    throw gh::InputError("--velocity-dt makes the increment from the frame's velocities: it takes no --reference or --reference-frame");
  if ((a.format == "yade-text" || a.format == "csv") && a.reference.empty() && !by_velocity)
    throw gh::InputError("--format " + a.format + ": the file holds one state; give the earlier one as --reference FILE2" +
                         (a.format == "csv" ? " (or --velocity-dt DT with velocity columns)" : ""));
  const auto frames = read_frames(a.file, a.format);
  const int k = a.frame >= 0 ? a.frame : static_cast<int>(frames.size()) - 1;
  if (k >= static_cast<int>(frames.size()))
    throw gh::InputError("--frame " + std::to_string(k) + ": " + a.file + " has " + std::to_string(frames.size()) + " frames (0.." +
                         std::to_string(frames.size() - 1) + ")");
  const auto& frame = frames[static_cast<std::size_t>(k)];
  gh::specimen::DumpFrame reference;
  std::string how;
  if (by_velocity) {
    reference = gh::scenario::frame_before_by_velocity(frame, a.velocity_dt);
    how = "increments v*dt with dt = " + gh::format_number(a.velocity_dt) + " s";
  } else {
    const auto ref_frames = a.reference.empty() ? frames : read_frames(a.reference, a.format);
    const std::string ref_name = a.reference.empty() ? a.file : a.reference;
    const int j = a.reference_frame >= 0 ? a.reference_frame : (a.reference.empty() ? k - 1 : static_cast<int>(ref_frames.size()) - 1);
    if (j < 0 || j >= static_cast<int>(ref_frames.size()))
      throw gh::InputError("reference frame " + std::to_string(j) + ": " + ref_name + " has " + std::to_string(ref_frames.size()) +
                           " frames" + (j < 0 ? " (frame 0 has no frame before it: give --reference-frame or --reference)" : ""));
    reference = ref_frames[static_cast<std::size_t>(j)];
    how = "minus timestep " + std::to_string(reference.timestep) + " of " + ref_name;
  }
  const fs::path out(a.out);
  // The snapshot's folder (the current one when --out names a bare file) is checked like every output.
  gh::OutputDir dir = gh::OutputDir::claim(out.has_parent_path() ? out.parent_path() : fs::path("."), gh::OutputDir::Existing::reuse);
  gh::scenario::write_imported_snapshot(out, frame, reference);
  dir.keep();
  if (!global.quiet)
    std::fprintf(stderr, "convert: %s: %zu spheres, timestep %lld %s -> %s\n", a.file.c_str(), frame.size(),
                 static_cast<long long>(frame.timestep), how.c_str(), a.out.c_str());
}

void add_convert(CLI::App& app, gh::cli::Global& global) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand("convert", "another code's simulation (LAMMPS/LIGGGHTS dump, YADE text export, CSV with ids) as a snapshot for hhd, vortices and analyze");
  cmd->add_option("FILE", args->file, "the dump (dump custom with id, x y z or xu yu zu, radius or diameter), YADE text export or CSV")->required();
  cmd->add_option("--format", args->format,
                  "lammps-dump (LAMMPS/LIGGGHTS dump custom; frames matched by id), yade-text (yade.export.text, one "
                  "state per file, spheres matched by line order; needs --reference) or csv (columns id,x,y,z,r or diameter, "
                  "optional vx,vy,vz,wx,wy,wz and '# box' / '# timestep' lines; one state, matched by id)")
      ->check(CLI::IsMember({"lammps-dump", "yade-text", "csv"}))->capture_default_str();
  cmd->add_option("--out", args->out, "snapshot CSV to write (the format of a run's snapshots/eps_*.csv)")->required();
  cmd->add_option("--frame", args->frame, "frame of FILE, counted from 0 in file order (default: the last)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--reference", args->reference, "dump holding the reference frame of the increment (default: FILE itself)");
  cmd->add_option("--reference-frame", args->reference_frame,
                  "frame of the reference (default: the frame before --frame in FILE, the last frame of --reference)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--velocity-dt", args->velocity_dt,
                  "the increment as velocity × this time step [s] of the frame alone (it needs velocities), instead of two frames")
      ->check(CLI::PositiveNumber);
  cmd->callback([args, &global] { convert(*args, global); });
}

const gh::cli::Register reg(80, add_convert);

}  // namespace
