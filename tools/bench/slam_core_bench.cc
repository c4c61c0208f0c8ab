// The SLAM core's per-frame costs against their sizes: one pose-cell step (attractor dynamics,
// path integration, a view cell's injection) against the grid size, and one experience-map
// relaxation iteration (RatSLAM's, least squares by Gauss-Newton and by Ceres) against the number
// of experiences.
#include <benchmark/benchmark.h>

#include <cmath>

#include "latentslam/slam/experience_map.h"
#include "latentslam/slam/pose_cells.h"
#include "latentslam/util/random.h"

namespace lslam {
namespace {

// A drone-like stream: 0.08 m forward and a little turn per frame, a known view cell every few
// frames (so energy is injected somewhere), new ones otherwise.
void BM_PoseCellsStep(benchmark::State& state) {
  PoseCellOptions o;
  o.dim_xy = int(state.range(0));
  PoseCells cells(o);
  Random rng(3);
  int next_cell = 0;
  int64_t frame = 0;
  for (auto _ : state) {
    const int view = (frame % 5 == 0 && next_cell > 20) ? rng.Int(0, next_cell - 15) : next_cell++;
    benchmark::DoNotOptimize(cells.Step(view, Motion{0.08, 0.0, 0.02 * std::sin(0.01 * double(frame))}));
    ++frame;
  }
  state.SetLabel(std::to_string(o.dim_xy) + "x" + std::to_string(o.dim_xy) + "x" + std::to_string(o.dim_th));
}
BENCHMARK(BM_PoseCellsStep)->Arg(11)->Arg(21)->Arg(31)->Arg(41)->Unit(benchmark::kMillisecond);

// A chain of n experiences 0.5 m apart (placed a few cm off) with a loop link back every 100.
void LoopedChain(int n, std::vector<Experience>& exps, std::vector<ExperienceLink>& links) {
  for (int i = 0; i < n; ++i) {
    exps[size_t(i)].view_cell = i;
    exps[size_t(i)].pose = {0.5 * i + 0.01 * (i % 7), 0.02 * (i % 5), 0.0};
    if (i > 0) links.push_back({i - 1, i, 0.5, 0.0, 0.0, false});
    if (i >= 100 && i % 100 == 0) links.push_back({i, i - 100, 50.0, 3.14159, 0.0, true});
  }
}

// `iterate` (one relaxation iteration) timed on LoopedChain(state.range(0)).
template <class Iterate>
void OnALoopedChain(benchmark::State& state, Iterate iterate, const ExperienceMapOptions& options = {}) {
  const int n = int(state.range(0));
  std::vector<Experience> exps(static_cast<size_t>(n));
  std::vector<ExperienceLink> links;
  LoopedChain(n, exps, links);
  ExperienceMap map(options, PoseCellGrid{});
  map.Restore(exps, links);
  for (auto _ : state) iterate(map);
  state.counters["us_per_experience"] =
      benchmark::Counter(double(n) * 1e-6, benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
  state.counters["links"] = double(links.size());
}

// One iteration of RatSLAM's relaxation (every frame runs relaxation_loops of them).
void BM_ExperienceMapRelax(benchmark::State& state) {
  OnALoopedChain(state, [](ExperienceMap& map) { map.Relax(1); });
}
BENCHMARK(BM_ExperienceMapRelax)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// One Gauss-Newton iteration of the least-squares relaxation (a closing frame runs up to
// least_squares_iterations of them; other frames none).
void BM_ExperienceMapLeastSquares(benchmark::State& state) {
  OnALoopedChain(state, [](ExperienceMap& map) { map.SolveLeastSquares(1); });
}
BENCHMARK(BM_ExperienceMapLeastSquares)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// One Levenberg-Marquardt iteration of the same fit with Ceres, closures under Cauchy's loss
// (least_squares_solver ceres; the problem is built afresh each time, as a closing frame does).
void BM_ExperienceMapCeres(benchmark::State& state) {
  ExperienceMapOptions options;
  options.least_squares_solver = GraphSolver::kCeres;
  options.least_squares_closure_loss_m = 0.3;
  OnALoopedChain(
      state, [](ExperienceMap& map) { map.SolveLeastSquares(1); }, options);
}
BENCHMARK(BM_ExperienceMapCeres)->Arg(1000)->Arg(10000)->Arg(100000)->Unit(benchmark::kMillisecond);

// Times a closing frame's solve (up to 10 Gauss-Newton iterations) of the map `exps`, `links`, in
// a window of state.range(1) round the last link (0: the whole graph; least_squares_window) that
// grows until one twice as large moves it by no more than state.range(2) micrometres (0: the
// window stays; least_squares_window_settle_m). The map is restored before each, untimed.
void TimeClosureSolve(benchmark::State& state, const std::vector<Experience>& exps,
                      const std::vector<ExperienceLink>& links) {
  ExperienceMapOptions options;
  options.least_squares_window = int(state.range(1));
  options.least_squares_window_settle_m = 1e-6 * double(state.range(2));
  ExperienceMap map(options, PoseCellGrid{});
  for (auto _ : state) {
    state.PauseTiming();
    map.Restore(exps, links);
    state.ResumeTiming();
    map.SolveLeastSquares(options.least_squares_iterations);
  }
}

// The looped chain of state.range(0) experiences as built: every link disagrees with the poses
// by centimetres, so the solve moves the whole graph.
void BM_ExperienceMapClosureSolve(benchmark::State& state) {
  std::vector<Experience> exps(static_cast<size_t>(state.range(0)));
  std::vector<ExperienceLink> links;
  LoopedChain(int(state.range(0)), exps, links);
  TimeClosureSolve(state, exps, links);
}
BENCHMARK(BM_ExperienceMapClosureSolve)
    ->Args({300, 0, 0})
    ->Args({1000, 0, 0})
    ->Args({10000, 0, 0})
    ->Args({100000, 0, 0})
    ->Args({10000, 1000, 0})
    ->Args({100000, 1000, 0})
    ->Args({100000, 3000, 0})
    ->Unit(benchmark::kMillisecond);

// A closure on a map already at its least-squares fit, as every closure but the first finds it:
// the looped chain of state.range(0) experiences, solved (untimed), then a new closure from the
// newest experience onto the one 200 back (100 m of flight) that disagrees with the map by 0.2 m.
void BM_ExperienceMapCloseALoop(benchmark::State& state) {
  const int n = int(state.range(0));
  std::vector<Experience> exps(static_cast<size_t>(n));
  std::vector<ExperienceLink> links;
  LoopedChain(n, exps, links);
  ExperienceMap fitted(ExperienceMapOptions{}, PoseCellGrid{});
  fitted.Restore(exps, links);
  fitted.SolveLeastSquares(100);
  links.push_back({n - 1, n - 201, 100.2, 3.14159, 0.0, true});
  TimeClosureSolve(state, fitted.experiences(), links);
}
BENCHMARK(BM_ExperienceMapCloseALoop)
    ->Args({10000, 0, 0})
    ->Args({100000, 0, 0})
    ->Args({100000, 300, 0})
    ->Args({100000, 300, 1000})
    ->Args({100000, 300, 10000})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace lslam

BENCHMARK_MAIN();
