// grainhodge run SCENARIO.toml --out DIR [--force]: a plane strain or triaxial compression test
// (docs/scenario.md). The scenario is validated completely before anything is created.
// grainhodge run --resume DIR: continues DIR's run from its last checkpoint (the scenario's path is
// kept in DIR/run.json).
// Without SCENARIO: the built-in small example, end to end (builtin_example.hpp).
// Under mpiexec (`mpiexec -n N grainhodge run SCENARIO --out DIR`) a compression or passive wall
// test is split into one domain per rank (RunOptions::mpi; scenario/ranked_engine.hpp); rank 0
// claims the folder, writes the files and prints.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>

#include "builtin_example.hpp"
#include "command.hpp"
#include "core/error.hpp"
#include "core/json.hpp"
#include "core/output_dir.hpp"
#include "dem/mpi_domain.hpp"
#include "scenario/compression_test.hpp"
#include "scenario/passive_wall.hpp"
#include "scenario/preflight.hpp"

namespace {

struct RunCliOptions {
  std::string scenario;
  std::string out;
  std::string resume;  // run folder to continue
  bool force = false;
};

// What a finished run wrote, one line per kind of file.
void list_outputs(const std::filesystem::path& out) {
  namespace fs = std::filesystem;
  std::size_t snapshots = 0;
  std::string series;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(out / "snapshots", ec)) {
    if (e.path().extension() == ".csv") ++snapshots;
    if (e.path().extension() == ".xdmf") series += (series.empty() ? "" : ", ") + e.path().filename().string();
  }
  std::printf("wrote into %s:\n", out.c_str());
  std::printf("  timeseries.csv     stresses, strains, void ratio, coordination per row\n");
  std::printf("  summary.json       the run's figures (peak, I, steps, timings)\n");
  std::printf("  run.log            progress and events\n");
  std::printf("  checkpoint.bin     state for --resume\n");
  std::printf("  snapshots/         %zu CSV snapshots (eps_<strain>.csv)%s%s\n", snapshots, series.empty() ? "" : "; ParaView: ",
              series.c_str());
}

// Claims the run folder once every input check has passed (a refused input leaves nothing behind);
// it stays, with what the run wrote, whatever happens next, and is locked while the result lives.
gh::OutputDir claim(const std::filesystem::path& out, const RunCliOptions& o, const gh::scenario::RunOptions& ro, const std::string& scenario) {
  gh::OutputDir dir = gh::scenario::claim_run_folder(out, ro.resume, o.force, scenario, o.resume.empty() ? "--out" : "--resume",
                                                      "use --force to write into it anyway, --resume to continue it");
  dir.keep();
  return dir;
}

void print_passive(const std::filesystem::path& out, const gh::scenario::PassiveWallSummary& s) {
  std::printf("%s: passive wall, %zu spheres, H = %.4g m, K0 = %.3f, peak K = %.3f at u/H = %.4f (Rankine's phi %.1f deg), "
              "u/H = %.4f after %lld steps (+%lld preparation), I = %.3g, %.1f s\n",
              out.c_str(), s.spheres, s.height, s.k0, s.kp, s.kp_displacement, s.phi_rankine_deg, s.final_displacement,
              static_cast<long long>(s.push_steps), static_cast<long long>(s.preparation_steps), s.inertial_number, s.wall_seconds);
}

void print_summary(const std::filesystem::path& out, const gh::scenario::RunSummary& s, const gh::cli::Global& global) {
  std::printf("%s: %zu spheres, eps1 = %.4f after %lld steps (+%lld consolidation), peak phi = %.1f deg at eps1 = %.4f, "
              "max |sigma_lateral/sigma_c - 1| = %.2f %% after eps1 = 0.1 %%, I = %.3g, %.1f s\n",
              out.c_str(), s.spheres, s.final_strain, static_cast<long long>(s.shear_steps),
              static_cast<long long>(s.consolidation_steps), s.peak_phi_deg, s.peak_eps1, 100 * s.max_lateral_error,
              s.inertial_number, s.wall_seconds);
  if (!global.quiet) list_outputs(out);
}

// A checked test in its folder: in one process, or under mpiexec on every rank of MPI_COMM_WORLD
// (RunOptions::mpi: rank 0 claims the folder, writes the files and prints; command.hpp: on_ranks
// says how a failure or a stop ends them). `test(ro)` runs it and prints its summary when asked.
void run_test(const std::filesystem::path& out, const RunCliOptions& o, gh::scenario::RunOptions ro, const std::string& scenario,
              const gh::cli::Global& global, const std::function<void(const gh::scenario::RunOptions&, bool print)>& test) {
  if (!gh::dem::launched_by_mpiexec()) {
    const gh::OutputDir dir = claim(out, o, ro, scenario);
    test(ro, true);
    return;
  }
  ro.mpi = true;
  std::optional<gh::OutputDir> dir;
  gh::cli::on_ranks([&] { dir.emplace(claim(out, o, ro, scenario)); },
                    [&](int rank) {
                      ro.quiet = global.quiet || rank != 0;
                      test(ro, rank == 0);
                    });
}

void run_cmd(const RunCliOptions& o, const gh::cli::Global& global) {
  namespace fs = std::filesystem;
  gh::scenario::RunOptions ro;
  ro.quiet = global.quiet;
  ro.threads = global.threads;
  ro.limits = global.limits();
  fs::path out(o.out);
  std::string scenario = o.scenario;
  if (!o.resume.empty()) {
    if (!o.out.empty() && fs::path(o.out) != fs::path(o.resume)) throw gh::InputError("--resume DIR continues DIR itself; drop --out");
    out = o.resume;
    if (!fs::is_directory(out)) throw gh::InputError("--resume: no run folder '" + o.resume + "'");
    if (fs::is_regular_file(out / "summary.json")) {
      // summary.json is written last: the run is complete, there is nothing to continue.
      const gh::Json j = gh::read_json(out / "summary.json");
      if (j.value("test", std::string()) == "passive_wall")
        std::printf("%s: the run finished already (u/H = %.4f after %lld push steps); nothing to resume "
                    "(run it again with --force to recompute)\n",
                    out.c_str(), j.value("final_u_over_h", 0.0), static_cast<long long>(j.value("push_steps", 0)));
      else
        std::printf("%s: the run finished already (eps1 = %.4f after %lld shearing steps); nothing to resume "
                    "(run it again with --force to recompute)\n",
                    out.c_str(), j.value("final_strain", 0.0), static_cast<long long>(j.value("shear_steps", 0)));
      return;
    }
    if (scenario.empty()) {
      if (!fs::is_regular_file(out / "run.json"))
        throw gh::InputError("--resume: '" + (out / "run.json").string() + "' is missing (give the scenario file too)");
      scenario = gh::read_json(out / "run.json").value("scenario", std::string());
    }
    ro.resume = true;
  } else if (o.out.empty()) {
    throw gh::InputError("--out DIR is required (or --resume DIR)");
  } else if (scenario.empty()) {
    if (gh::dem::launched_by_mpiexec()) throw gh::InputError("the built-in example runs in one process: start it without mpiexec");
    gh::cli::run_builtin_example(o.out, o.force, global);
    return;
  }
  // Every check that needs no output folder first: a refused input leaves nothing behind (the
  // passive wall test reads its packing before anything is written into the folder).
  if (gh::scenario::is_passive_wall_file(scenario)) {
    const gh::scenario::PassiveWallScenario sc = gh::scenario::load_passive_wall(scenario);
    gh::scenario::preflight(sc, ro.limits);
    run_test(out, o, ro, scenario, global, [&](const gh::scenario::RunOptions& r, bool print) {
      const auto s = gh::scenario::run_passive_wall(sc, out, r);
      if (print) print_passive(out, s);
    });
    return;
  }
  const gh::scenario::Scenario sc = gh::scenario::load_scenario(scenario);
  gh::scenario::preflight(sc, ro.limits);
  run_test(out, o, ro, scenario, global, [&](const gh::scenario::RunOptions& r, bool print) {
    const auto s = gh::scenario::run_compression(sc, out, r);
    if (print) print_summary(out, s, global);
  });
}

void add_run(CLI::App& app, gh::cli::Global& global) {
  auto opts = std::make_shared<RunCliOptions>();
  auto* cmd = app.add_subcommand("run",
                                 "run a compression test (plane strain or triaxial) or a 2D passive wall test from a scenario TOML file; without one, "
                                 "the built-in small example end to end (specimen, test, HHD, vortices, analysis, figures)");
  cmd->add_option("scenario", opts->scenario, "scenario file (TOML, docs/scenario.md); omit for the built-in example");
  cmd->add_option("--out", opts->out, "run folder: timeseries.csv, summary.json, run.log, snapshots/, checkpoint.bin (required unless --resume)");
  cmd->add_option("--resume", opts->resume, "continue the run in this folder from its last checkpoint (SIGINT/SIGTERM write one; default: a new run)");
  cmd->add_flag("--force", opts->force,
                "write into a non-empty --out folder (an earlier run's snapshots/, timeseries.csv, checkpoint.bin and summary.json there are removed first)");
  cmd->callback([opts, &global] { gh::cli::said_by_rank_0([&] { run_cmd(*opts, global); }); });
}

static const gh::cli::Register reg(20, add_run);

}  // namespace
