// grainhodge specimen CONFIG.toml --out DIR [--force]: generates a compacted specimen
// (docs/specimen.md) and writes DIR/specimen.csv, DIR/specimen.json and DIR/specimen.xdmf + specimen.h5 (ParaView).
// Every input problem is reported before any work (exit 2) and nothing is written then.
// Under mpiexec (`mpiexec -n N grainhodge specimen CONFIG --out DIR`) the compaction is split into
// one domain per rank (SpecimenParams::mpi: the same packing, bit for bit); rank 0 claims the
// folder, writes the files and prints.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "command.hpp"
#include "core/config.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "core/output_dir.hpp"
#include "core/units.hpp"
#include "dem/mpi_domain.hpp"
#include "specimen/config.hpp"
#include "specimen/generator.hpp"

namespace {

struct SpecimenOptions {
  std::string config;
  std::string out;
  bool force = false;
};

void run_specimen(const SpecimenOptions& o, const gh::cli::Global& global) {
  auto cfg = gh::Config::load(o.config);
  auto p = gh::specimen::read_specimen_config(cfg);
  p.quiet = global.quiet;
  p.threads = global.threads;
  gh::specimen::validate(p);
  const auto estimate = gh::specimen::preflight(p, global.limits());
  const bool ranks = gh::dem::launched_by_mpiexec();
  const bool speaks = !ranks || gh::dem::mpiexec_rank() == 0;
  if (speaks)
    for (const auto& w : estimate.warnings) std::fprintf(stderr, "grainhodge: warning: %s\n", w.c_str());
  const std::filesystem::path dir(o.out);
  std::optional<gh::OutputDir> out;
  const auto claim = [&] {
    out.emplace(gh::OutputDir::claim(dir, o.force ? gh::OutputDir::Existing::reuse : gh::OutputDir::Existing::refuse_nonempty));
    if (!global.quiet)
      std::fprintf(stderr, "specimen: about %.0f spheres expected, memory estimate %s%s\n", estimate.spheres,
                   gh::format_bytes(estimate.memory_bytes).c_str(),
                   ranks ? (", split into " + std::to_string(gh::dem::mpiexec_ranks()) + " MPI ranks").c_str() : "");
  };
  const auto work = [&](int rank) {
    p.mpi = ranks;
    p.quiet = global.quiet || rank != 0;
    gh::specimen::SpecimenResult r;
    try {
      r = gh::specimen::generate(p);
    } catch (...) {
      out.reset();  // a generation that failed leaves no folder (here: on ranks, MPI_Abort unwinds nothing)
      throw;
    }
    if (rank != 0) return;
    out->keep();  // from here on its files are written
    gh::specimen::write_specimen_outputs(dir, p, r, o.config);
    if (!global.quiet)
      std::fprintf(stderr, "specimen: %zu spheres, e0 = %.4f, Z = %.2f, grading deviation %.2f %%, %ld steps, %.1f s -> %s\n", r.packing.size(),
                   r.e0, r.coordination, 100.0 * r.grading_deviation, r.steps, r.seconds, (dir / "specimen.csv").string().c_str());
    if (!r.e0_met)
      throw gh::RuntimeFailure("e0 = " + std::to_string(r.e0) + " misses the target " + std::to_string(p.e0) + " by more than " +
                               std::to_string(p.compaction.e0_tolerance) + " (files written for inspection)");
  };
  if (!ranks) {
    claim();
    work(0);
    return;
  }
  gh::cli::on_ranks(claim, work);
}

void add_specimen(CLI::App& app, gh::cli::Global& global) {
  auto opts = std::make_shared<SpecimenOptions>();
  auto* cmd = app.add_subcommand("specimen", "generate a compacted specimen (x,y,z,r CSV) from a grading curve, e0 and confining stress");
  cmd->add_option("config", opts->config, "specimen TOML file (docs/specimen.md)")->required();
  cmd->add_option("--out", opts->out, "output directory")->required();
  cmd->add_flag("--force", opts->force, "write into a non-empty output folder (overwrites its specimen files)");
  cmd->callback([opts, &global] { gh::cli::said_by_rank_0([&] { run_specimen(*opts, global); }); });
}

static const gh::cli::Register reg(10, add_specimen);

}  // namespace
