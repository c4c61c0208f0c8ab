#include "latentslam/slam/latent_view_cells.h"

#include <gtest/gtest.h>

#include <cmath>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/random.h"

namespace lslam {
namespace {

// Hands out whatever descriptor the test sets.
class FixedProvider : public DescriptorProvider {
 public:
  explicit FixedProvider(int n) : d(size_t(n)) {}
  int size() const override { return int(d.size()); }
  const float* Encode(const FrameView&) override { return d.data(); }
  const float* uncertainty() const override { return u.empty() ? nullptr : u.data(); }
  std::string name() const override { return "model.pt"; }
  std::vector<float> d, u;
};

LatentViewCellOptions Options(double threshold) {
  LatentViewCellOptions o;
  o.threshold = threshold;
  return o;
}

TEST(LatentViewCellsTest, CosineMatchingMakesAndReusesCells) {
  FixedProvider p(3);
  LatentViewCells cells(Options(0.1), p);
  p.d = {1, 0, 0};
  ViewCellMatch m = cells.Observe({});
  EXPECT_TRUE(m.created);
  EXPECT_EQ(m.cell, 0);
  EXPECT_EQ(m.best_cell, -1);
  p.d = {5, 0.5f, 0};  // same direction, other length: cos = 0.995, distance 0.005
  m = cells.Observe({});
  EXPECT_FALSE(m.created);
  EXPECT_EQ(m.cell, 0);
  EXPECT_NEAR(m.best_distance, 1 - 5 / std::sqrt(25.25), 1e-6);
  p.d = {0, 1, 0};  // orthogonal: distance 1, a new cell, still reporting the nearest old one
  m = cells.Observe({});
  EXPECT_TRUE(m.created);
  EXPECT_EQ(m.cell, 1);
  EXPECT_EQ(m.best_cell, 0);
  EXPECT_NEAR(m.best_distance, 1.0, 1e-6);
  p.d = {-1, 0, 0};  // opposite: distance 2, not the same place
  EXPECT_TRUE(cells.Observe({}).created);
  EXPECT_EQ(cells.size(), 3);
  EXPECT_FLOAT_EQ(cells.descriptor(1)[1], 1.0f);  // stored unit length
}

// A frame the posterior is unsure of (a blank wall) is no view: it matches nothing and makes no
// cell, however close its descriptor is; the threshold is on the mean std over the dimensions.
TEST(LatentViewCellsTest, AnUncertainFrameIsNoView) {
  FixedProvider p(2);
  LatentViewCellOptions o = Options(0.1);
  o.max_uncertainty = 0.13;
  LatentViewCells cells(o, p);
  p.d = {1, 0};
  p.u = {0.1f, 0.1f};
  EXPECT_TRUE(cells.Observe({}).created);
  p.u = {0.1f, 0.2f};  // mean 0.15: no view, although the descriptor is cell 0's
  ViewCellMatch m = cells.Observe({});
  EXPECT_EQ(m.cell, -1);
  EXPECT_FALSE(m.created);
  EXPECT_EQ(m.best_cell, -1);
  p.d = {0, 1};
  EXPECT_EQ(cells.Observe({}).cell, -1);
  EXPECT_EQ(cells.size(), 1);
  p.u = {0.12f, 0.12f};  // below the limit again: matched as usual
  m = cells.Observe({});
  EXPECT_EQ(m.cell, 1);
  EXPECT_TRUE(m.created);
  // Off (0), or a provider that does not know its uncertainty: every frame is a view.
  p.u = {5, 5};
  LatentViewCells off(Options(0.1), p);
  EXPECT_EQ(off.Observe({}).cell, 0);
  // The first frame of a run is a view however uncertain: the map needs a first experience.
  LatentViewCells fresh(o, p);
  EXPECT_EQ(fresh.Observe({}).cell, 0);
  EXPECT_EQ(fresh.Observe({}).cell, -1);
  p.u.clear();
  EXPECT_EQ(cells.Observe({}).cell, 1);
}

// A model that outputs NaN or Inf would make every frame a new cell: refused, naming the model.
TEST(LatentViewCellsTest, NonFiniteDescriptorsAreRefused) {
  FixedProvider p(3);
  LatentViewCells cells(Options(0.1), p);
  p.d = {1, 0, 0};
  cells.Observe({});
  for (const float bad : {std::nanf(""), INFINITY}) {
    p.d = {1, bad, 0};
    const std::string msg = testing::ErrorOf<DataError>([&] { cells.Observe({}); });
    testing::ExpectOneLineWith(msg, {"model.pt", "frame 1", "NaN or Inf"});
  }
  EXPECT_EQ(cells.size(), 1) << "no cell made of it";
}

// With many cells the matrix-vector match finds exactly the brute-force nearest cell.
TEST(LatentViewCellsTest, MatchesBruteForceOverManyCells) {
  constexpr int kDim = 32, kCells = 20000;
  FixedProvider p(kDim);
  LatentViewCells cells(Options(0.0), p);  // threshold 0: every distinct descriptor is a cell
  Random rng(9);
  std::vector<std::vector<float>> stored;
  for (int i = 0; i < kCells; ++i) {
    for (auto& x : p.d) x = float(rng.Normal());
    cells.Observe({});
    double n = 0;
    for (float x : p.d) n += double(x) * x;
    std::vector<float> unit(p.d);
    for (auto& x : unit) x = float(x / std::sqrt(n));
    stored.push_back(unit);
  }
  ASSERT_EQ(cells.size(), kCells);
  for (int q = 0; q < 50; ++q) {
    for (auto& x : p.d) x = float(rng.Normal());
    double best = -2, norm = 0;
    int best_i = -1;
    for (float x : p.d) norm += double(x) * x;
    for (int i = 0; i < kCells; ++i) {
      double dot = 0;
      for (int k = 0; k < kDim; ++k) dot += double(stored[size_t(i)][size_t(k)]) * p.d[size_t(k)];
      if (dot / std::sqrt(norm) > best) best = dot / std::sqrt(norm), best_i = i;
    }
    const ViewCellMatch m = cells.Observe({});
    EXPECT_EQ(m.best_cell, best_i);
    EXPECT_NEAR(m.best_distance, 1 - best, 1e-5);
  }
}

// The graph index (cell_index.h) with ef above the number of cells makes the exact search's
// decisions on a flight-like sequence: 150 places visited three times with noise, so frames both
// make cells and match them; cells restored from a map (--load-map) are searched too.
TEST(LatentViewCellsTest, TheGraphSearchMakesTheExactSearchsCells) {
  constexpr int kDim = 16;
  Random rng(21);
  std::vector<std::vector<float>> places(150, std::vector<float>(kDim));
  for (auto& place : places) {
    for (auto& x : place) x = float(rng.Normal());
  }
  FixedProvider exact_p(kDim), graph_p(kDim);
  LatentViewCellOptions exact_o = Options(0.05), graph_o = Options(0.05);
  graph_o.index.search = CellSearch::kHnsw;
  graph_o.index.hnsw_ef = 100000;
  LatentViewCells exact(exact_o, exact_p), graph(graph_o, graph_p);
  exact.Restore(places[0].data()), graph.Restore(places[0].data());
  int matched = 0;
  for (int k = 0; k < 450; ++k) {
    for (int i = 0; i < kDim; ++i)
      exact_p.d[size_t(i)] = places[size_t(k % 150)][size_t(i)] + 0.1f * float(rng.Normal());
    graph_p.d = exact_p.d;
    const ViewCellMatch e = exact.Observe({}), g = graph.Observe({});
    ASSERT_EQ(g.cell, e.cell) << "frame " << k;
    ASSERT_EQ(g.created, e.created) << "frame " << k;
    ASSERT_EQ(g.best_cell, e.best_cell) << "frame " << k;
    EXPECT_NEAR(g.best_distance, e.best_distance, 1e-5) << "frame " << k;
    matched += e.created ? 0 : 1;
  }
  EXPECT_EQ(graph.size(), exact.size());
  EXPECT_GT(matched, 100);  // revisits matched, not only new cells
  EXPECT_GT(exact.size(), 100);
}

}  // namespace
}  // namespace lslam
