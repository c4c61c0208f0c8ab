#include "latentslam/slam/block_cholesky.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <set>
#include <utility>
#include <vector>

#include "latentslam/util/random.h"

namespace lslam {
namespace {

// A symmetric positive definite matrix of n 3x3 blocks over a graph: each edge (i, j) adds
// J^T J for a random 3x6 J on blocks i and j, each block adds I. Held as the pattern
// BlockCholesky takes and as the dense matrix it stands for.
struct BlockSystem {
  std::vector<int> first, rows;
  std::vector<Eigen::Matrix3d> blocks;
  Eigen::MatrixXd dense;

  BlockSystem(int n, const std::vector<std::pair<int, int>>& edges, Random& rng)
      : dense(Eigen::MatrixXd::Identity(3 * n, 3 * n)) {
    std::vector<std::set<int>> columns(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) columns[size_t(i)].insert(i);
    for (const auto& [i, j] : edges) {
      Eigen::MatrixXd jac(3, 6);
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 6; ++c) jac(r, c) = rng.Uniform(-1, 1);
      }
      Eigen::MatrixXd h = jac.transpose() * jac;
      const int at[2] = {3 * i, 3 * j};
      for (int a = 0; a < 2; ++a) {
        for (int b = 0; b < 2; ++b) dense.block<3, 3>(at[a], at[b]) += h.block<3, 3>(3 * a, 3 * b);
      }
      columns[size_t(i)].insert(j);
      columns[size_t(j)].insert(i);
    }
    first.push_back(0);
    for (int j = 0; j < n; ++j) {
      for (const int i : columns[size_t(j)]) {
        rows.push_back(i);
        blocks.push_back(dense.block<3, 3>(3 * i, 3 * j));
      }
      first.push_back(int(rows.size()));
    }
  }
};

// A random graph of n blocks: a ring (every order of it fills in) and `extra` chords.
std::vector<std::pair<int, int>> RingWithChords(int n, int extra, Random& rng) {
  std::vector<std::pair<int, int>> edges;
  for (int i = 0; i < n; ++i) edges.emplace_back(i, (i + 1) % n);
  for (int e = 0; e < extra; ++e) {
    const int i = rng.Int(0, n - 1), j = rng.Int(0, n - 1);
    if (i != j) edges.emplace_back(i, j);
  }
  return edges;
}

// The solve against the dense one. Cholesky is backward stable: the computed x solves a matrix
// within about 3m u |H| of H (m unknowns, unit roundoff u; Higham 2002, thm 10.4), so x is within
// cond(H) times that of the true solution, relative; the bound below is 10x that.
void ExpectSolves(const BlockSystem& s, BlockCholesky& factor, Random& rng) {
  factor.Analyse(s.first, s.rows);
  ASSERT_TRUE(factor.Factorise(s.blocks));
  const Eigen::Index m = s.dense.rows();
  Eigen::VectorXd b(m);
  for (Eigen::Index i = 0; i < m; ++i) b[i] = rng.Uniform(-1, 1);
  const Eigen::VectorXd truth = s.dense.ldlt().solve(b);
  Eigen::VectorXd x = b;
  factor.Solve(x);
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(s.dense);
  const double cond = eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
  const double bound = 10 * 3 * double(m) * 0x1.0p-53 * cond;
  EXPECT_LE((x - truth).norm() / truth.norm(), bound) << m << " unknowns, cond " << cond;
}

TEST(BlockCholeskyTest, SolvesRingsWithChordsAsTheDenseFactorisationDoes) {
  Random rng(11);
  BlockCholesky factor;  // one for all: each Analyse starts afresh
  for (const int n : {1, 2, 5, 40, 200}) {
    for (const int extra : {0, 3, n / 2}) {
      const BlockSystem s(n, RingWithChords(n, extra, rng), rng);
      ExpectSolves(s, factor, rng);
    }
  }
}

TEST(BlockCholeskyTest, SolvesAChainAndAFullMatrix) {
  Random rng(12);
  BlockCholesky factor;
  std::vector<std::pair<int, int>> chain, all;
  for (int i = 0; i + 1 < 30; ++i) chain.emplace_back(i, i + 1);
  for (int i = 0; i < 8; ++i) {
    for (int j = i + 1; j < 8; ++j) all.emplace_back(i, j);
  }
  ExpectSolves(BlockSystem(30, chain, rng), factor, rng);
  ExpectSolves(BlockSystem(8, all, rng), factor, rng);
}

TEST(BlockCholeskyTest, AMatrixThatIsNotPositiveDefiniteIsRefused) {
  Random rng(13);
  BlockSystem s(6, RingWithChords(6, 2, rng), rng);
  BlockCholesky factor;
  factor.Analyse(s.first, s.rows);
  ASSERT_TRUE(factor.Factorise(s.blocks));
  // Block 4's diagonal made negative: H has a negative eigenvalue (e_12^T H e_12 < 0).
  const int diagonal = int(std::find(s.rows.begin() + s.first[4], s.rows.begin() + s.first[5], 4) - s.rows.begin());
  s.blocks[size_t(diagonal)](0, 0) = -1e3;
  EXPECT_FALSE(factor.Factorise(s.blocks));
}

}  // namespace
}  // namespace lslam
