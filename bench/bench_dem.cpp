// Micro-benchmarks of the DEM kernels: one contact-law evaluation, the neighbour search, and a
// whole engine step on a dense random packing. Run: build/bench/bench_dem
#include <benchmark/benchmark.h>

#include <random>

#include "dem/engine.hpp"
#include "dem/neighbours.hpp"

using namespace gh;
using namespace gh::dem;

namespace {

// A dense-ish random polydisperse packing on a jittered lattice (radii 1:3, slight overlaps).
Spheres lattice_packing(int per_side, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double spacing = 2.5e-3;
  const int n = per_side * per_side * per_side;
  Vec3Array x(3, n);
  Eigen::VectorXd r(n);
  int k = 0;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j)
      for (int l = 0; l < per_side; ++l, ++k) {
        x.col(k) = spacing * Vec3(i + 0.05 * u(rng), j + 0.05 * u(rng), l + 0.05 * u(rng));
        r[k] = 0.5 * spacing * (1.02 + 0.1 * u(rng));
      }
  return sort_spatially(make_spheres(x, r, 2550.0));
}

void BM_ContactLaw(benchmark::State& state) {
  const PairMaterial mat{Material{}};
  ContactGeometry g{};
  if (!sphere_sphere_geometry(Vec3(0, 0, 0), Vec3(2.49e-3, 1e-5, 0), 1.25e-3, 1.25e-3, g)) {
    state.SkipWithError("spheres do not touch");
    return;
  }
  Vec3 fs(1e-3, 2e-3, 0), mom(1e-7, 0, 2e-7);
  const Vec3 n_old = Vec3(1, 1e-4, 0).normalized();
  LawDissipation diss;
  for (auto _ : state) {
    const ContactPhysics ph = sphere_sphere_physics(mat, 1.25e-3, 1.25e-3);
    rotate_with_contact(n_old, g.normal, 1e-7, fs, mom);
    benchmark::DoNotOptimize(apply_contact_law<LawOptions<Twist::shared>>(ph, g, Vec3(1e-4, 2e-4, 0), Vec3(0, 0, 0.1), 1e-7, fs, mom, diss));
    benchmark::ClobberMemory();
  }
}
BENCHMARK(BM_ContactLaw);

void BM_NeighbourSearch(benchmark::State& state) {
  const Spheres s = lattice_packing(static_cast<int>(state.range(0)), 1);
  for (auto _ : state) benchmark::DoNotOptimize(find_sphere_pairs(s.position, s.radius, 1e-4));
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.size()));
}
BENCHMARK(BM_NeighbourSearch)->Arg(12)->Arg(22);

void BM_EngineStep(benchmark::State& state) {
  EngineParams p;
  p.threads = 1;
  p.track_energy = state.range(1) != 0;
  const Spheres s = lattice_packing(static_cast<int>(state.range(0)), 2);
  Box box;
  box.lo = s.position.rowwise().minCoeff().array() - 1.5e-3;
  box.hi = s.position.rowwise().maxCoeff().array() + 1.5e-3;
  Engine e(s, Material{}, box_walls(box, WallMaterial{}), p);
  e.run(50);
  for (auto _ : state) e.step();
  state.SetItemsProcessed(state.iterations() * static_cast<long>(s.size()));  // particle-steps
  state.counters["contacts_per_sphere"] = 2.0 * static_cast<double>(e.touching_pairs()) / static_cast<double>(s.size());
}
BENCHMARK(BM_EngineStep)->Args({12, 0})->Args({22, 0})->Args({22, 1});

}  // namespace

BENCHMARK_MAIN();
