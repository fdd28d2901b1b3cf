// grainhodge bench: DEM throughput on a packing, for side-by-side comparison with YADE and LAMMPS
// (docs/performance.md). Six fixed frictionless walls at the packing's box, the paper's material,
// dt = 0.5·R_min/sqrt(E_c/ρ); 100 unmeasured steps, then the measured ones.
// Under mpiexec (`mpiexec -n N grainhodge bench ...`, OpenMPI's or PMI's variables set) the run is
// split into one domain per rank (dem/mpi_domain.hpp) and rank 0 prints the whole run's figures
// with the ghosts' share and the bytes they cost per step.
#include <mpi.h>
#include <omp.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "command.hpp"
#include "core/error.hpp"
#include "dem/engine.hpp"
#include "dem/mpi_domain.hpp"
#include "specimen/packing.hpp"

namespace {

struct BenchOptions {
  std::string packing;
  long steps = 1000;
  bool track_energy = false;
};

// The same bench split into domains, one per MPI rank.
void run_bench_mpi(const BenchOptions& o, const gh::dem::Engine& whole) {
  const gh::dem::MpiSession mpi;
  {
    gh::dem::MpiDomain domain(whole, MPI_COMM_WORLD);
    domain.run(100);
    MPI_Barrier(MPI_COMM_WORLD);
    const long builds0 = domain.redistributions();
    const auto t0 = std::chrono::steady_clock::now();
    domain.run(o.steps);
    MPI_Barrier(MPI_COMM_WORLD);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    double mine[2] = {static_cast<double>(domain.ghosts()), domain.ghost_bytes_sent_per_step()}, sum[2];
    MPI_Reduce(mine, sum, 2, MPI_DOUBLE, MPI_SUM, 0, MPI_COMM_WORLD);
    if (domain.rank() == 0) {
      const double n = static_cast<double>(whole.spheres().size());
      std::printf("grainhodge N=%zu steps=%ld ranks=%d threads_per_rank=%d wall_s=%.3f rebuilds=%ld\n",
                  whole.spheres().size(), o.steps, domain.ranks(), whole.threads(), seconds,
                  domain.redistributions() - builds0);
      std::printf("ghosts: %.0f (%.1f %% of the spheres), ghost messages %.0f bytes per step\n", sum[0],
                  100.0 * sum[0] / n, sum[1]);
      std::printf("particle-steps/s: %.4e\n", n * static_cast<double>(o.steps) / seconds);
    }
  }
}

void run_bench(const BenchOptions& o, const gh::cli::Global&) {
  if (o.steps <= 0) throw gh::InputError("--steps must be positive");
  const auto packing = gh::specimen::read_packing(o.packing);
  gh::dem::Material mat;  // the paper's constants
  auto spheres = gh::dem::sort_spatially(gh::dem::make_spheres(packing.centres, packing.radii, mat.density));
  gh::dem::EngineParams params;
  params.dt = 0.5 * gh::dem::p_wave_time_step(spheres, mat);
  params.damping = 0.08;
  params.track_energy = o.track_energy;
  gh::dem::Engine engine(std::move(spheres), mat, gh::dem::box_walls(packing.walls(), gh::dem::WallMaterial{}), params);
  if (gh::dem::launched_by_mpiexec()) return run_bench_mpi(o, engine);
  engine.run(100);
  const auto rebuilds0 = engine.neighbour_rebuilds();
  const auto t0 = std::chrono::steady_clock::now();
  engine.run(o.steps);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(packing.size());
  std::printf("grainhodge N=%zu steps=%ld threads=%d wall_s=%.3f dt=%.3e contacts_per_sphere=%.2f candidates_per_sphere=%.2f rebuilds=%lld\n",
              packing.size(), o.steps, omp_get_max_threads(), seconds, engine.params().dt,
              2.0 * static_cast<double>(engine.touching_pairs()) / n,
              static_cast<double>(engine.pair_contacts().size()) / n,
              static_cast<long long>(engine.neighbour_rebuilds() - rebuilds0));
  std::printf("engine memory: %.0f bytes per sphere\n", static_cast<double>(engine.memory_bytes()) / n);
  std::printf("particle-steps/s: %.4e\n", n * static_cast<double>(o.steps) / seconds);
}

void add_bench(CLI::App& app, gh::cli::Global& global) {
  auto opts = std::make_shared<BenchOptions>();
  auto* cmd = app.add_subcommand("bench", "DEM throughput on a packing (particle-steps per second)");
  cmd->add_option("--packing", opts->packing, "packing CSV (x,y,z,r in m; optional '# box' line)")->required();
  cmd->add_option("--steps", opts->steps, "measured steps (after 100 unmeasured ones)")->capture_default_str();
  cmd->add_flag("--track-energy", opts->track_energy, "keep the energy balance during the run (off: as YADE's default)");
  cmd->callback([opts, &global] { run_bench(*opts, global); });
}

const gh::cli::Register reg(90, add_bench);

}  // namespace
