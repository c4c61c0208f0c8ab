#include "latentslam/slam/cell_index.h"

#include <hnswlib/hnswlib.h>

#include <Eigen/Core>

namespace lslam {

// hnswlib's inner-product space: distance 1 - <a, b>, the cosine distance of unit vectors. The
// graph stores the vectors itself (internal ids are the order of insertion, so the cell ids).
struct CellIndex::Graph {
  Graph(int dim, const CellSearchOptions& o, size_t capacity)
      : space(size_t(dim)), hnsw(&space, capacity, size_t(o.hnsw_m), size_t(o.hnsw_ef_construction)) {
    hnsw.setEf(size_t(o.hnsw_ef));
  }
  hnswlib::InnerProductSpace space;
  hnswlib::HierarchicalNSW<float> hnsw;
};

CellIndex::CellIndex(int dim, const CellSearchOptions& options) : dim_(dim) {
  if (options.search == CellSearch::kHnsw) graph_ = std::make_unique<Graph>(dim_, options, 1024);
}

CellIndex::~CellIndex() = default;

void CellIndex::Reserve(int cells) {
  if (graph_) {
    if (size_t(cells) > graph_->hnsw.max_elements_) graph_->hnsw.resizeIndex(size_t(cells));
    return;
  }
  rows_.reserve(size_t(cells) * size_t(dim_));
  scores_.reserve(size_t(cells));
}

void CellIndex::SetSearchEf(int ef) {
  if (graph_) graph_->hnsw.setEf(size_t(ef));
}

const float* CellIndex::row(int id) const {
  if (graph_) return reinterpret_cast<const float*>(graph_->hnsw.getDataByInternalId(hnswlib::tableint(id)));
  return rows_.data() + size_t(id) * size_t(dim_);
}

void CellIndex::Add(const float* cell) {
  if (graph_) {
    auto& h = graph_->hnsw;
    if (h.cur_element_count == h.max_elements_) h.resizeIndex(2 * h.max_elements_);
    h.addPoint(cell, hnswlib::labeltype(count_));
  } else {
    rows_.insert(rows_.end(), cell, cell + dim_);
  }
  ++count_;
}

CellIndex::Nearest CellIndex::Find(const float* query) {
  if (count_ == 0) return {};
  if (graph_) {
    auto found = graph_->hnsw.searchKnn(query, 1);
    return {int(found.top().second), 1.f - found.top().first};
  }
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  scores_.resize(size_t(count_));
  Eigen::Map<Eigen::VectorXf> scores(scores_.data(), count_);
  scores.noalias() =
      Eigen::Map<const Matrix>(rows_.data(), count_, dim_) * Eigen::Map<const Eigen::VectorXf>(query, dim_);
  Eigen::Index best = 0;
  const float cosine = scores.maxCoeff(&best);
  return {int(best), cosine};
}

}  // namespace lslam
