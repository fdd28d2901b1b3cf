// The machine's own limits, for the roofline of the DEM step (docs/performance.md, "Roofline"):
// memory bandwidth at working sets from L1 to main memory, and the peak double-precision
// arithmetic rate of this build's code (portable: SSE2, two doubles per instruction; with
// -DGH_ARCH=x86-64-v3 or -v4 the compiler may use AVX2 / AVX-512 and FMA). One thread.
//   build/bench/bench_machine                          (bench/roofline.sh runs it with the rest)
// Bytes are counted as STREAM does (what the loop reads and writes, no write-allocate traffic).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <vector>

namespace {

// The working sets: every array of a kernel together holds about this many bytes.
void working_sets(benchmark::internal::Benchmark* b) {
  for (long kib : {32L, 256L, 768L, 4096L, 16384L, 65536L, 262144L}) b->Arg(kib);
}

std::size_t doubles_per_array(const benchmark::State& state, int arrays) {
  return static_cast<std::size_t>(state.range(0)) * 1024 / sizeof(double) / static_cast<std::size_t>(arrays);
}

// Read only: the sum of one array in 16 partial sums (lane-wise, so the compiler vectorises them
// and the additions do not wait on each other).
void BM_Read(benchmark::State& state) {
  constexpr std::size_t kLanes = 16;
  const std::size_t n = doubles_per_array(state, 1) / kLanes * kLanes;
  std::vector<double> a(n, 1.0);
  for (auto _ : state) {
    double s[kLanes] = {};
    for (std::size_t i = 0; i < n; i += kLanes)
      for (std::size_t k = 0; k < kLanes; ++k) s[k] += a[i + k];
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<long>(state.iterations() * n * sizeof(double)));
}
BENCHMARK(BM_Read)->Apply(working_sets);

// Read and write the same array, as the contacts' history is (a = s·a + t): 16 bytes a double.
void BM_Update(benchmark::State& state) {
  const std::size_t n = doubles_per_array(state, 1);
  std::vector<double> a(n, 1.0);
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) a[i] = 0.999 * a[i] + 0.001;
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<long>(state.iterations() * n * 2 * sizeof(double)));
}
BENCHMARK(BM_Update)->Apply(working_sets);

// STREAM's triad, a = b + s·c: 24 bytes a double.
void BM_Triad(benchmark::State& state) {
  const std::size_t n = doubles_per_array(state, 3);
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  for (auto _ : state) {
    for (std::size_t i = 0; i < n; ++i) a[i] = b[i] + 3.0 * c[i];
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(static_cast<long>(state.iterations() * n * 3 * sizeof(double)));
}
BENCHMARK(BM_Triad)->Apply(working_sets);

// Peak arithmetic: 24 independent x ← x·a + b in registers (a multiply and an add, or one FMA
// where the build has it: 2 flops each), enough chains to hide the latency of the pipelines.
void BM_Flops(benchmark::State& state) {
  constexpr int kChains = 24;  // 12 SSE registers: more would spill
  constexpr long kRounds = 1 << 14;
  double x[kChains];
  for (int k = 0; k < kChains; ++k) x[k] = 1.0 + 1e-3 * k;
  const double a = 0.999999, b = 1e-7;
  for (auto _ : state) {
    for (long r = 0; r < kRounds; ++r)
      for (int k = 0; k < kChains; ++k) x[k] = x[k] * a + b;
    benchmark::DoNotOptimize(x);
  }
  state.counters["flop/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kRounds * kChains * 2.0,
                                                benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Flops);

}  // namespace

BENCHMARK_MAIN();
