// Micro-benchmarks of the HHD stages on jittered-grid clouds (DEM-like: ~1/3 of the stiffness
// off-diagonals positive). Arguments are nodes per side; the node count is side³.
#include <benchmark/benchmark.h>

#include <random>

#include "hhd/decompose.hpp"
#include "mesh/triangulate.hpp"

namespace {

Eigen::MatrixXd cloud(int n) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.3, 0.3);
  Eigen::MatrixXd p(3, static_cast<Eigen::Index>(n) * n * n);
  Eigen::Index c = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i, ++c) p.col(c) = Eigen::Vector3d(i + u(rng), j + u(rng), k + u(rng)) * 1e-3;
  return p;
}

Eigen::MatrixXd field(const Eigen::MatrixXd& p) {
  Eigen::MatrixXd d(3, p.cols());
  for (Eigen::Index i = 0; i < p.cols(); ++i)
    d.col(i) = Eigen::Vector3d(std::sin(300 * p(1, i)), std::cos(200 * p(2, i)), std::sin(100 * p(0, i))) * 1e-5;
  return d;
}

void BM_Triangulate(benchmark::State& state) {
  const Eigen::MatrixXd p = cloud(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(gh::mesh::triangulate(p, {}, {}, {}));
  state.counters["nodes"] = static_cast<double>(p.cols());
}

void BM_Stiffness(benchmark::State& state) {
  const gh::mesh::SimplexMesh m = gh::mesh::triangulate(cloud(static_cast<int>(state.range(0))), {}, {}, {});
  const gh::hhd::P1Geometry geo = gh::hhd::p1_geometry(m);
  for (auto _ : state) benchmark::DoNotOptimize(gh::hhd::stiffness(m, geo));
  state.counters["cells"] = static_cast<double>(m.cell_count());
}

// One Dirichlet set: setup (factorisation or AMG hierarchy) plus one solve.
void solve_bench(benchmark::State& state, gh::hhd::SolverKind kind) {
  const gh::mesh::SimplexMesh m = gh::mesh::triangulate(cloud(static_cast<int>(state.range(0))), {}, {}, {});
  const gh::hhd::P1Geometry geo = gh::hhd::p1_geometry(m);
  const gh::hhd::SparseMatrix L = gh::hhd::stiffness(m, geo);
  const Eigen::VectorXd b = gh::hhd::weak_divergence(m, geo, gh::hhd::cell_means(m, field(m.points)));
  gh::hhd::SolverOptions opt;
  opt.kind = kind;
  int iterations = 0;
  for (auto _ : state) {
    gh::hhd::DirichletSolver solver(L, m.is_boundary, 3, opt);
    gh::hhd::SolveReport report;
    benchmark::DoNotOptimize(solver.solve(b, "u", &report));
    iterations = report.iterations;
  }
  state.counters["unknowns"] = static_cast<double>(m.node_count());
  state.counters["iterations"] = iterations;
}
void BM_SolveCholmod(benchmark::State& state) { solve_bench(state, gh::hhd::SolverKind::direct); }
void BM_SolveAmg(benchmark::State& state) { solve_bench(state, gh::hhd::SolverKind::amg); }

void BM_Decompose(benchmark::State& state) {
  const Eigen::MatrixXd p = cloud(static_cast<int>(state.range(0)));
  gh::hhd::Options opt;
  opt.virtual_nodes.enabled = false;
  const gh::hhd::Input in{p, field(p), {}};
  for (auto _ : state) benchmark::DoNotOptimize(gh::hhd::decompose(in, opt));
  state.counters["nodes"] = static_cast<double>(p.cols());
}

void BM_VirtualNodes(benchmark::State& state) {
  const Eigen::MatrixXd p = cloud(20);
  gh::hhd::VirtualOptions opt;
  opt.distance = 0.01 * static_cast<double>(state.range(0));
  opt.spacing = 0.001;
  opt.radius = 0.016 * static_cast<double>(state.range(0));
  Eigen::Index count = 0;
  for (auto _ : state) count = gh::hhd::pad_with_virtual_nodes(p, field(p), opt).virtual_count;
  state.counters["virtual_nodes"] = static_cast<double>(count);
}

}  // namespace

BENCHMARK(BM_Triangulate)->Arg(20)->Arg(38)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Stiffness)->Arg(20)->Arg(38)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveCholmod)->Arg(20)->Arg(30)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SolveAmg)->Arg(20)->Arg(38)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Decompose)->Arg(20)->Arg(38)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_VirtualNodes)->Arg(1)->Arg(3)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
