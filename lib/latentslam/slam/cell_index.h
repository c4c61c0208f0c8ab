// The latent view cells' store of unit descriptors and the search for the cell nearest a query in
// cosine distance. Exact: every cell, one matrix-vector product over a contiguous row-major
// matrix (4 x dim bytes per cell; about 20 ms at 1e6 cells of 64 floats, docs/BENCHMARKS.md). Approximate: a
// hierarchical navigable small-world graph (Malkov & Yashunin, "Efficient and robust approximate
// nearest neighbor search using Hierarchical Navigable Small World graphs", IEEE TPAMI 2018;
// Debian's hnswlib), built as cells are added, for maps of 1e6 cells and more: it visits a few
// thousand cells instead of all, and may miss the true nearest (its recall against exact search is
// measured in tools/bench/view_cells_bench.cc). With `hnsw_ef` at least the number of cells its
// search visits every cell reachable in the graph, which is every cell in practice.
#pragma once

#include <memory>
#include <vector>

#include "latentslam/util/config.h"

namespace lslam {

enum class CellSearch { kExact, kHnsw };
inline const config::Names<CellSearch> kCellSearchNames = {{CellSearch::kExact, "exact"}, {CellSearch::kHnsw, "hnsw"}};

struct CellSearchOptions {
  CellSearch search = CellSearch::kExact;
  int hnsw_m = 16;                 // links per cell and layer (2x on the bottom layer)
  int hnsw_ef_construction = 100;  // candidates kept while linking a new cell
  int hnsw_ef = 64;                // candidates kept while searching: recall against time
};

class CellIndex {
 public:
  CellIndex(int dim, const CellSearchOptions& options);
  ~CellIndex();
  CellIndex(const CellIndex&) = delete;
  CellIndex& operator=(const CellIndex&) = delete;

  struct Nearest {
    int cell = -1;       // -1 when there is no cell
    float cosine = 0.f;  // cos(query, cell)
  };
  // The cell nearest the unit vector `query` (dim floats).
  Nearest Find(const float* query);
  // Appends the unit vector `cell` as cell size().
  void Add(const float* cell);

  void Reserve(int cells);
  // The graph search's ef from now on (no effect on the exact search).
  void SetSearchEf(int ef);
  int size() const { return count_; }
  const float* row(int id) const;

 private:
  struct Graph;
  int dim_;
  int count_ = 0;
  std::vector<float> rows_;    // exact search: count_ x dim_
  std::vector<float> scores_;  // exact search: count_
  std::unique_ptr<Graph> graph_;
};

}  // namespace lslam
