// One core's fp32 peak, the yardstick for the achieved GFLOP/s of docs/BENCHMARKS.md: twelve
// independent AVX-512 FMA chains (16 lanes x 2 FLOP each), enough to cover the FMA latency.
// PLATFORM-NOTES.md quotes about 161 GFLOP/s for this loop on this Zen 5 EPYC.
#include <benchmark/benchmark.h>
#include <immintrin.h>

namespace {

constexpr int kChains = 12;
constexpr int kRounds = 4096;  // FMAs per chain per benchmark iteration

__attribute__((target("avx512f"))) void Fma(benchmark::State& state) {
  __m512 acc[kChains];
  for (int k = 0; k < kChains; ++k) acc[k] = _mm512_set1_ps(float(k));
  const __m512 a = _mm512_set1_ps(0.999999f), b = _mm512_set1_ps(1e-7f);
  for (auto _ : state) {
    for (int r = 0; r < kRounds; ++r) {
      for (int k = 0; k < kChains; ++k) acc[k] = _mm512_fmadd_ps(acc[k], a, b);
    }
    for (int k = 0; k < kChains; ++k) benchmark::DoNotOptimize(acc[k]);
  }
  state.counters["GFLOP/s"] =
      benchmark::Counter(double(state.iterations()) * kRounds * kChains * 16 * 2 / 1e9, benchmark::Counter::kIsRate);
}

void BM_Avx512FmaPeak(benchmark::State& state) {
  if (!__builtin_cpu_supports("avx512f")) {
    state.SkipWithError("this CPU has no AVX-512");
    return;
  }
  Fma(state);
}

}  // namespace

BENCHMARK(BM_Avx512FmaPeak)->MinTime(2.0);
BENCHMARK_MAIN();
