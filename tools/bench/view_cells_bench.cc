// Latent view-cell matching time and memory against the number of stored cells (32-d
// descriptors): one matrix-vector product over a contiguous matrix.
#include <benchmark/benchmark.h>

#include "latentslam/slam/latent_view_cells.h"
#include "latentslam/util/random.h"

namespace lslam {
namespace {

class RandomProvider : public DescriptorProvider {
 public:
  RandomProvider() : d(32), rng(1) {}
  int size() const override { return 32; }
  const float* Encode(const FrameView&) override {
    for (auto& x : d) x = float(rng.Normal());
    return d.data();
  }
  std::vector<float> d;
  Random rng;
};

void BM_LatentMatch(benchmark::State& state) {
  RandomProvider p;
  LatentViewCellOptions o;
  o.threshold = 2.0;  // every query matches, so the map stays at range(0) cells
  LatentViewCells cells(o, p);
  cells.Reserve(int(state.range(0)));
  for (int64_t i = 0; i < state.range(0); ++i) cells.Restore(p.Encode({}));
  for (auto _ : state) benchmark::DoNotOptimize(cells.Observe({}));  // includes drawing 32 normals
  state.counters["cells"] = double(cells.size());
  state.counters["bytes_per_cell"] = 32.0 * sizeof(float);
}
BENCHMARK(BM_LatentMatch)->RangeMultiplier(10)->Range(1000, 1000000)->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lslam

BENCHMARK_MAIN();
