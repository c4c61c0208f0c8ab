// Latent view-cell matching time and memory against the number of stored cells: the exact search
// (one matrix-vector product over a contiguous matrix) and the graph index (cell_index.h), its
// recall@1 against the exact search, its build time and its memory.
#include <benchmark/benchmark.h>

#include <Eigen/Core>

#include <chrono>
#include <fstream>
#include <map>
#include <memory>

#include "latentslam/slam/cell_index.h"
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

// The shipped model's descriptor size. Cells are random directions: the hardest case for a graph
// index (no structure to exploit); real descriptors cluster along the routes flown.
constexpr int kDim = 64;

double ResidentMiB() {
  std::ifstream statm("/proc/self/statm");
  double pages = 0, resident = 0;
  statm >> pages >> resident;
  return resident * 4096.0 / (1 << 20);
}

void Unit(Random& rng, float* v) {
  for (int i = 0; i < kDim; ++i) v[i] = float(rng.Normal());
  Eigen::Map<Eigen::VectorXf>(v, kDim).normalize();
}

// n cells in both indexes, built once per size and kept for every benchmark of that size.
struct Cells {
  std::unique_ptr<CellIndex> exact, graph;
  double graph_build_s = 0, exact_mib = 0, graph_mib = 0;
};

const Cells& CellsOf(int n) {
  static std::map<int, Cells> built;
  if (auto it = built.find(n); it != built.end()) return it->second;
  Cells& c = built[n];
  Random rng{uint64_t(n)};
  std::vector<float> v(kDim);
  double before = ResidentMiB();
  CellSearchOptions graph;
  graph.search = CellSearch::kHnsw;
  c.exact = std::make_unique<CellIndex>(kDim, CellSearchOptions{});
  c.exact->Reserve(n);
  for (int i = 0; i < n; ++i) Unit(rng, v.data()), c.exact->Add(v.data());
  c.exact_mib = ResidentMiB() - before;
  before = ResidentMiB();
  c.graph = std::make_unique<CellIndex>(kDim, graph);
  c.graph->Reserve(n);
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < n; ++i) c.graph->Add(c.exact->row(i));
  c.graph_build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  c.graph_mib = ResidentMiB() - before;
  return c;
}

// Queries as a run makes them: half revisits (a stored cell plus noise, 0.02 from it in cosine
// distance, inside the shipped model's match threshold 0.04), half new places (a random direction).
std::vector<std::vector<float>> Queries(int n, int count) {
  Random rng{uint64_t(n) + 1};
  std::vector<std::vector<float>> queries(static_cast<size_t>(count), std::vector<float>(kDim));
  std::vector<float> noise(kDim);
  const Cells& c = CellsOf(n);
  for (int k = 0; k < count; ++k) {
    float* q = queries[size_t(k)].data();
    if (k % 2 == 0) {
      Unit(rng, noise.data());
      const float* cell = c.exact->row(rng.Int(0, n - 1));
      for (int i = 0; i < kDim; ++i) q[i] = cell[i] + 0.2f * noise[size_t(i)];
      Eigen::Map<Eigen::VectorXf>(q, kDim).normalize();
    } else {
      Unit(rng, q);
    }
  }
  return queries;
}

// range(0) cells, range(1): 0 exact, else the graph with ef = range(1).
void BM_CellSearch(benchmark::State& state) {
  const int n = int(state.range(0)), ef = int(state.range(1));
  const Cells& c = CellsOf(n);
  CellIndex& index = ef == 0 ? *c.exact : *c.graph;
  const std::vector<std::vector<float>> queries = Queries(n, 1000);
  std::vector<CellIndex::Nearest> exact_best(queries.size());
  for (size_t k = 0; k < queries.size(); ++k) exact_best[k] = c.exact->Find(queries[k].data());
  if (ef > 0) index.SetSearchEf(ef);  // the same graph, searched with this ef
  // recall@1: the exact search's nearest cell found; the same outcome: at the match threshold 0.04
  // both match the same cell or neither matches (what changes the map).
  int hits[2] = {0, 0}, same = 0;
  const auto matched = [](const CellIndex::Nearest& m) { return 1.0f - m.cosine <= 0.04f ? m.cell : -1; };
  for (size_t k = 0; k < queries.size(); ++k) {
    const CellIndex::Nearest found = index.Find(queries[k].data());
    hits[k % 2] += found.cell == exact_best[k].cell;
    same += matched(found) == matched(exact_best[k]);
  }
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(index.Find(queries[k].data()));
    k = (k + 1) % queries.size();
  }
  state.counters["recall_at_1_revisits"] = double(hits[0]) / double(queries.size() / 2);
  state.counters["recall_at_1_new_places"] = double(hits[1]) / double(queries.size() / 2);
  state.counters["same_outcome"] = double(same) / double(queries.size());
  state.counters["build_s"] = ef == 0 ? 0.0 : c.graph_build_s;
  state.counters["bytes_per_cell"] = (ef == 0 ? c.exact_mib : c.graph_mib) * double(1 << 20) / double(n);
}
BENCHMARK(BM_CellSearch)->ArgsProduct({{10000, 100000, 1000000}, {0, 16, 64, 256}})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lslam

BENCHMARK_MAIN();
