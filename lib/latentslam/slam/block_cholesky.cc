#include "latentslam/slam/block_cholesky.h"

#include <cmath>

namespace lslam {
namespace {

// The Cholesky factor of a 3x3 block (its lower triangle read) and that factor's inverse, written
// out: Eigen's general LLT and triangular solve cost more than the arithmetic on blocks this small.
// False unless the block is positive definite.
bool Cholesky3(const Eigen::Matrix3d& a, Eigen::Matrix3d& l, Eigen::Matrix3d& inverse) {
  const double d0 = a(0, 0);
  if (!(d0 > 0)) return false;
  const double l00 = std::sqrt(d0);
  const double l10 = a(1, 0) / l00, l20 = a(2, 0) / l00;
  const double d1 = a(1, 1) - l10 * l10;
  if (!(d1 > 0)) return false;
  const double l11 = std::sqrt(d1);
  const double l21 = (a(2, 1) - l20 * l10) / l11;
  const double d2 = a(2, 2) - l20 * l20 - l21 * l21;
  if (!(d2 > 0)) return false;
  const double l22 = std::sqrt(d2);
  l << l00, 0, 0, l10, l11, 0, l20, l21, l22;
  const double m00 = 1 / l00, m11 = 1 / l11, m22 = 1 / l22;
  const double m10 = -l10 * m00 * m11, m21 = -l21 * m11 * m22;
  const double m20 = -(l20 * m00 + l21 * m10) * m22;
  inverse << m00, 0, 0, m10, m11, 0, m20, m21, m22;
  return true;
}

}  // namespace

void BlockCholesky::Analyse(const std::vector<int>& first, const std::vector<int>& rows) {
  first_ = first;
  rows_ = rows;
  n_ = int(first.size()) - 1;
  const size_t n = size_t(n_);
  // The elimination tree (Liu's algorithm, with path compression through `ancestor`).
  std::vector<int>& parent = parent_;
  std::vector<int>& ancestor = ancestor_;
  parent.assign(n, -1);
  ancestor.assign(n, -1);
  for (int k = 0; k < n_; ++k) {
    for (int p = first[size_t(k)]; p < first[size_t(k) + 1]; ++p) {
      for (int i = rows[size_t(p)]; i != -1 && i < k;) {
        const int next = ancestor[size_t(i)];
        ancestor[size_t(i)] = k;
        if (next == -1) parent[size_t(i)] = k;
        i = next;
      }
    }
  }
  // Row k's pattern: the nodes reached from column k's upper entries up the tree, each path
  // stacked so that a node comes after the nodes below it.
  std::vector<int>& mark = mark_;
  std::vector<int>& path = path_;
  std::vector<int>& stack = stack_;
  std::vector<int>& count = count_;  // blocks per column of L, its diagonal included
  mark.assign(n, -1);
  path.resize(n);
  stack.resize(n);
  count.assign(n, 1);
  row_first_.assign(n + 1, 0);
  row_columns_.clear();
  for (int k = 0; k < n_; ++k) {
    mark[size_t(k)] = k;
    size_t top = n;
    for (int p = first[size_t(k)]; p < first[size_t(k) + 1]; ++p) {
      size_t len = 0;
      for (int i = rows[size_t(p)]; i < k && mark[size_t(i)] != k; i = parent[size_t(i)]) {
        path[len++] = i;
        mark[size_t(i)] = k;
      }
      while (len > 0) stack[--top] = path[--len];
    }
    for (size_t t = top; t < n; ++t) {
      row_columns_.push_back(stack[t]);
      ++count[size_t(stack[t])];
    }
    row_first_[size_t(k) + 1] = int(row_columns_.size());
  }
  // Column storage, and where each row entry goes: columns fill in increasing row order.
  l_first_.assign(n + 1, 0);
  for (size_t j = 0; j < n; ++j) l_first_[j + 1] = l_first_[j] + count[j];
  l_rows_.assign(size_t(l_first_[n]), 0);
  std::vector<int>& next = next_;
  next.assign(l_first_.begin(), l_first_.end() - 1);
  for (int k = 0; k < n_; ++k) l_rows_[size_t(next[size_t(k)]++)] = k;  // the diagonal first
  row_slots_.resize(row_columns_.size());
  for (int k = 0; k < n_; ++k) {
    for (int t = row_first_[size_t(k)]; t < row_first_[size_t(k) + 1]; ++t) {
      const int slot = next[size_t(row_columns_[size_t(t)])]++;
      row_slots_[size_t(t)] = slot;
      l_rows_[size_t(slot)] = k;
    }
  }
  l_.resize(l_rows_.size());
  l_diagonal_inverse_.resize(n);
  work_.assign(n, Eigen::Matrix3d::Zero());
}

bool BlockCholesky::Factorise(const std::vector<Eigen::Matrix3d>& blocks) {
  const std::vector<int>& first = first_;
  const std::vector<int>& rows = rows_;
  for (int k = 0; k < n_; ++k) {
    // work(i) = H(i, k) for i <= k, then less L(i, j) L(k, j)^T over the columns j before i.
    for (int p = first[size_t(k)]; p < first[size_t(k) + 1]; ++p) {
      if (rows[size_t(p)] <= k) work_[size_t(rows[size_t(p)])] = blocks[size_t(p)];
    }
    Eigen::Matrix3d d = work_[size_t(k)];
    work_[size_t(k)].setZero();
    for (int t = row_first_[size_t(k)]; t < row_first_[size_t(k) + 1]; ++t) {
      const int i = row_columns_[size_t(t)];
      const int slot = row_slots_[size_t(t)];
      // L(k, i) L(i, i)^T = work(i)^T.
      const Eigen::Matrix3d lki = (l_diagonal_inverse_[size_t(i)] * work_[size_t(i)]).transpose();
      work_[size_t(i)].setZero();
      for (int q = l_first_[size_t(i)] + 1; q < slot; ++q) {
        work_[size_t(l_rows_[size_t(q)])].noalias() -= l_[size_t(q)] * lki.transpose();
      }
      d.noalias() -= lki * lki.transpose();
      l_[size_t(slot)] = lki;
    }
    if (!Cholesky3(d, l_[size_t(l_first_[size_t(k)])], l_diagonal_inverse_[size_t(k)])) return false;
  }
  return true;
}

void BlockCholesky::Solve(Eigen::VectorXd& b) const {
  // L y = b, column by column.
  for (int j = 0; j < n_; ++j) {
    const Eigen::Vector3d y = l_diagonal_inverse_[size_t(j)] * b.segment<3>(3 * j);
    b.segment<3>(3 * j) = y;
    for (int q = l_first_[size_t(j)] + 1; q < l_first_[size_t(j) + 1]; ++q) {
      b.segment<3>(3 * l_rows_[size_t(q)]).noalias() -= l_[size_t(q)] * y;
    }
  }
  // L^T x = y, from the last column back.
  for (int j = n_ - 1; j >= 0; --j) {
    Eigen::Vector3d x = b.segment<3>(3 * j);
    for (int q = l_first_[size_t(j)] + 1; q < l_first_[size_t(j) + 1]; ++q) {
      x.noalias() -= l_[size_t(q)].transpose() * b.segment<3>(3 * l_rows_[size_t(q)]);
    }
    b.segment<3>(3 * j) = l_diagonal_inverse_[size_t(j)].transpose() * x;
  }
}

}  // namespace lslam
