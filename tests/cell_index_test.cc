#include "latentslam/slam/cell_index.h"

#include <gtest/gtest.h>

#include <Eigen/Core>

#include <cstring>
#include <vector>

#include "latentslam/util/random.h"

namespace lslam {
namespace {

constexpr int kDim = 32;

std::vector<float> UnitVector(Random& rng) {
  std::vector<float> v(kDim);
  for (auto& x : v) x = float(rng.Normal());
  Eigen::Map<Eigen::VectorXf>(v.data(), kDim).normalize();
  return v;
}

// A query near a stored cell (a revisit: the cell plus noise) or anywhere (a new place).
std::vector<float> Query(Random& rng, const std::vector<std::vector<float>>& cells, int k) {
  if (k % 2 == 1) return UnitVector(rng);
  std::vector<float> q = cells[size_t(rng.Int(0, int(cells.size()) - 1))];
  const std::vector<float> noise = UnitVector(rng);
  for (int i = 0; i < kDim; ++i) q[size_t(i)] += 0.3f * noise[size_t(i)];
  Eigen::Map<Eigen::VectorXf>(q.data(), kDim).normalize();
  return q;
}

CellSearchOptions Graph(int ef) {
  CellSearchOptions o;
  o.search = CellSearch::kHnsw;
  o.hnsw_ef = ef;
  return o;
}

// `n` random unit cells, added to both indexes in the same order.
std::vector<std::vector<float>> AddToBoth(Random& rng, int n, CellIndex& exact, CellIndex& graph) {
  std::vector<std::vector<float>> cells;
  for (int i = 0; i < n; ++i) {
    cells.push_back(UnitVector(rng));
    exact.Add(cells.back().data());
    graph.Add(cells.back().data());
  }
  return cells;
}

TEST(CellIndexTest, ExactSearchFindsTheLargestCosine) {
  CellIndex index(3, {});
  EXPECT_EQ(index.Find(std::vector<float>{1, 0, 0}.data()).cell, -1);  // no cell yet
  const float a[3] = {1, 0, 0}, b[3] = {0, 1, 0}, c[3] = {0, 0.6f, 0.8f};
  index.Add(a), index.Add(b), index.Add(c);
  const float q[3] = {0, 0.8f, 0.6f};
  const CellIndex::Nearest n = index.Find(q);
  EXPECT_EQ(n.cell, 2);
  EXPECT_FLOAT_EQ(n.cosine, 0.96f);
  EXPECT_EQ(index.size(), 3);
  EXPECT_EQ(index.row(1)[1], 1.0f);
}

// With ef at least the number of cells, the graph's search expands every cell it reaches (its
// candidate list never fills), so it finds the exact nearest cell; 3,000 cells also make the
// graph grow past its first capacity (1,024) twice.
TEST(CellIndexTest, TheGraphSearchWithEfAtLeastTheCellsIsExact) {
  Random rng(7);
  CellIndex exact(kDim, {}), graph(kDim, Graph(4096));
  const std::vector<std::vector<float>> cells = AddToBoth(rng, 3000, exact, graph);
  ASSERT_EQ(graph.size(), 3000);
  for (int i : {0, 1023, 1024, 2999}) {
    EXPECT_EQ(std::memcmp(graph.row(i), cells[size_t(i)].data(), sizeof(float) * kDim), 0) << "cell " << i;
  }
  for (int k = 0; k < 400; ++k) {
    const std::vector<float> q = Query(rng, cells, k);
    const CellIndex::Nearest e = exact.Find(q.data()), g = graph.Find(q.data());
    ASSERT_EQ(g.cell, e.cell) << "query " << k;
    // Two float dot products of 32 terms of unit vectors: each within 32 x 2^-24 of the true one.
    EXPECT_NEAR(g.cosine, e.cosine, 4e-6) << "query " << k;
  }
}

// A small ef makes the search approximate: it may return a farther cell, never a nearer one than
// exists, and always a cell that is there with the cosine it has.
TEST(CellIndexTest, AnApproximateSearchReturnsARealCellNoNearerThanTheNearest) {
  Random rng(11);
  CellIndex exact(kDim, {}), graph(kDim, Graph(1));
  const std::vector<std::vector<float>> cells = AddToBoth(rng, 2000, exact, graph);
  for (int k = 0; k < 200; ++k) {
    const std::vector<float> q = Query(rng, cells, k);
    const CellIndex::Nearest e = exact.Find(q.data()), g = graph.Find(q.data());
    ASSERT_GE(g.cell, 0);
    ASSERT_LT(g.cell, 2000);
    const float cosine = Eigen::Map<const Eigen::VectorXf>(cells[size_t(g.cell)].data(), kDim)
                             .dot(Eigen::Map<const Eigen::VectorXf>(q.data(), kDim));
    EXPECT_NEAR(g.cosine, cosine, 4e-6) << "query " << k;
    EXPECT_LE(g.cosine, e.cosine + 4e-6f) << "query " << k;
  }
}

}  // namespace
}  // namespace lslam
