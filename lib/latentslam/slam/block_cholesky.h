// A sparse Cholesky factorisation H = L L^T of a symmetric positive definite matrix made of 3x3
// blocks, one block row and column per pose of a pose graph. Up-looking, as CSparse's cs_chol
// (Davis 2006, "Direct Methods for Sparse Linear Systems", ch. 4), but on blocks: the pattern is
// the poses' graph (9x fewer entries to walk than the scalar matrix's) and every operation is a
// fixed-size 3x3 product. The blocks come in the order they are eliminated: order the graph first
// (approximate minimum degree) to keep the fill small.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace lslam {

class BlockCholesky {
 public:
  // The symbolic factorisation of the pattern: block column j holds rows rows[first[j]] ..
  // rows[first[j + 1] - 1], sorted, both triangles, its diagonal among them (first has one entry
  // per column and one past the last).
  void Analyse(const std::vector<int>& first, const std::vector<int>& rows);
  // The numeric factorisation of H, whose block (rows[p], column of p) is blocks[p] (the
  // layout Analyse was given). False if H is not positive definite; Solve is then meaningless.
  bool Factorise(const std::vector<Eigen::Matrix3d>& blocks);
  // b <- H^-1 b, three entries per block.
  void Solve(Eigen::VectorXd& b) const;

 private:
  int n_ = 0;
  std::vector<int> first_, rows_;  // Analyse's pattern, read again by Factorise
  // L by block column: column j's diagonal block first, then those below it, rows increasing.
  std::vector<int> l_first_;
  std::vector<int> l_rows_;
  std::vector<Eigen::Matrix3d> l_;
  std::vector<Eigen::Matrix3d> l_diagonal_inverse_;  // per column, L(j, j)^-1
  // Row k of L (below the diagonal), in the order the up-looking step visits it: its columns and
  // where each of those blocks is stored.
  std::vector<int> row_first_;
  std::vector<int> row_columns_;
  std::vector<int> row_slots_;
  std::vector<Eigen::Matrix3d> work_;  // one block per row
  // Analyse's scratch, kept so that a solve on a graph no larger than the last allocates nothing.
  std::vector<int> parent_, ancestor_, mark_, path_, stack_, count_, next_;
};

}  // namespace lslam
