// The onboard posterior step through lslam-run's PosteriorFilter: preprocessing a frame (area
// resize to 64x64, normalise), the LSTM + posterior step, and copying the mean out. Args: frame
// width (height 3/4 of it), threads, backend (0: native oneDNN step, 1: libtorch's frozen,
// optimised TorchScript step, 2: the native step with its encoder in bf16). BM_PosteriorPreprocess times the
// preprocessing alone.
#include <benchmark/benchmark.h>

#include <vector>

#include "latentslam/infer/posterior_filter.h"
#include "latentslam/infer/torch_threads.h"

namespace lslam::infer {
namespace {

void BM_PosteriorEncode(benchmark::State& state) {
  SetTorchThreads(int(state.range(1)));
  const PosteriorBackend backends[] = {PosteriorBackend::kNative, PosteriorBackend::kLibtorch,
                                       PosteriorBackend::kNativeBf16};
  PosteriorFilter filter(DefaultModelPath(), backends[state.range(2)]);
  const int w = int(state.range(0)), h = w * 3 / 4;
  std::vector<uint8_t> rgb(size_t(w) * size_t(h) * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t((i * 2654435761u) >> 13);
  const float action[4] = {0.1f, -0.2f, 0.0f, 0.5f};
  const FrameView view{rgb.data(), w, h, action, 4};
  for (auto _ : state) benchmark::DoNotOptimize(filter.Encode(view));
  state.SetItemsProcessed(int64_t(state.iterations()));
  state.SetLabel(filter.info().backend);
}
BENCHMARK(BM_PosteriorEncode)
    ->Args({64, 1, 0})
    ->Args({160, 1, 0})
    ->Args({160, 2, 0})
    ->Args({160, 1, 1})
    ->Args({160, 2, 1})
    ->Args({160, 1, 2})
    ->Unit(benchmark::kMillisecond)
    ->MinTime(2.0);

void BM_PosteriorPreprocess(benchmark::State& state) {
  SetTorchThreads(1);
  PosteriorFilter filter(DefaultModelPath());
  std::vector<uint8_t> rgb(160 * 120 * 3);
  for (size_t i = 0; i < rgb.size(); ++i) rgb[i] = uint8_t((i * 2654435761u) >> 13);
  const FrameView view{rgb.data(), 160, 120, nullptr, 0};
  for (auto _ : state) benchmark::DoNotOptimize(filter.Preprocess(view));
}
BENCHMARK(BM_PosteriorPreprocess)->Unit(benchmark::kMillisecond)->MinTime(1.0);

}  // namespace
}  // namespace lslam::infer

BENCHMARK_MAIN();
