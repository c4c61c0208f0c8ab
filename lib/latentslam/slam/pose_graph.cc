#include "latentslam/slam/pose_graph.h"

#include <Eigen/OrderingMethods>
#include <algorithm>
#include <cmath>
#include <limits>

namespace lslam {
namespace {

// A pose no link reaches would leave the system singular; a tiny damping keeps it in place.
constexpr double kDamping = 1e-9;
// A step that moved no pose by more than this (m, or rad) leaves the next iteration the last
// iteration's factor of the normal matrix (a chord step: the gradient is new, the matrix not).
constexpr double kRefactoriseAbove = 0.05;

}  // namespace

void PoseGraphSolver::BuildPattern(const std::vector<PoseGraphLink>& links, int n, int fixed) {
  const int m = n - fixed;
  // Each free end of a link shares a block with itself and with the other end if that is free;
  // every free pose has its diagonal block.
  auto pairs = [&](auto&& add) {
    for (int p = 0; p < m; ++p) add(p, p);
    for (const PoseGraphLink& l : links) {
      const int a = l.from - fixed, b = l.to - fixed;
      if (a >= 0 && b >= 0) {
        add(a, b);
        add(b, a);
      }
    }
  };
  auto list = [&](auto&& place) {  // neighbours_ / first_neighbour_ by place
    first_neighbour_.assign(size_t(m) + 1, 0);
    pairs([&](int p, int) { ++first_neighbour_[size_t(place(p)) + 1]; });
    for (int p = 0; p < m; ++p) first_neighbour_[size_t(p) + 1] += first_neighbour_[size_t(p)];
    neighbours_.resize(size_t(first_neighbour_[size_t(m)]));
    fill_.assign(first_neighbour_.begin(), first_neighbour_.end() - 1);
    pairs([&](int p, int q) { neighbours_[size_t(fill_[size_t(place(p))]++)] = place(q); });
    // Sort and deduplicate each place's neighbours, compacting the list.
    int kept = 0;
    for (int p = 0; p < m; ++p) {
      const auto begin = neighbours_.begin() + first_neighbour_[size_t(p)];
      const auto end = neighbours_.begin() + first_neighbour_[size_t(p) + 1];
      std::sort(begin, end);
      const auto last = std::unique(begin, end);
      first_neighbour_[size_t(p)] = kept;
      kept = int(std::copy(begin, last, neighbours_.begin() + kept) - neighbours_.begin());
    }
    first_neighbour_[size_t(m)] = kept;
    neighbours_.resize(size_t(kept));
  };
  list([](int p) { return p; });
  pattern_.resize(m, m);
  pattern_.resizeNonZeros(Eigen::Index(neighbours_.size()));
  std::copy(first_neighbour_.begin(), first_neighbour_.end(), pattern_.outerIndexPtr());
  std::copy(neighbours_.begin(), neighbours_.end(), pattern_.innerIndexPtr());
  std::fill(pattern_.valuePtr(), pattern_.valuePtr() + neighbours_.size(), 1.0);
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> order;
  Eigen::AMDOrdering<int>()(pattern_, order);
  place_.resize(size_t(m));
  for (int k = 0; k < m; ++k) place_[size_t(order.indices()[k])] = k;
  list([this](int p) { return place_[size_t(p)]; });
  factor_.Analyse(first_neighbour_, neighbours_);
  h_.resize(neighbours_.size());
  diagonal_.resize(size_t(m));
  for (int p = 0; p < m; ++p) diagonal_[size_t(p)] = Block(p, p);
  blocks_.resize(links.size());
  for (size_t k = 0; k < links.size(); ++k) {
    const int a = links[k].from - fixed, b = links[k].to - fixed;
    const int pa = a >= 0 ? place_[size_t(a)] : -1, pb = b >= 0 ? place_[size_t(b)] : -1;
    blocks_[k] = {pa >= 0 ? Block(pa, pa) : -1, pa >= 0 && pb >= 0 ? Block(pa, pb) : -1,
                  pa >= 0 && pb >= 0 ? Block(pb, pa) : -1, pb >= 0 ? Block(pb, pb) : -1};
  }
}

int PoseGraphSolver::Block(int row_place, int column_place) const {
  const auto begin = neighbours_.begin() + first_neighbour_[size_t(column_place)];
  const auto end = neighbours_.begin() + first_neighbour_[size_t(column_place) + 1];
  return first_neighbour_[size_t(column_place)] + int(std::lower_bound(begin, end, row_place) - begin);
}

int PoseGraphSolver::Optimise(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations,
                              int fixed, double yaw_weight_m) {
  const int n = static_cast<int>(poses.size());
  fixed = std::clamp(fixed, 1, n);
  if (n <= fixed || links.empty()) return 0;
  BuildPattern(links, n, fixed);
  auto column = [&](int pose) { return 3 * place_[size_t(pose - fixed)]; };
  const double w_yaw = yaw_weight_m * yaw_weight_m;
  step_.resize(3 * (n - fixed));
  int it = 0;
  double last_step = std::numeric_limits<double>::infinity();
  while (it < iterations) {
    ++it;
    // After a step this small the normal matrix has barely changed: the last factor serves.
    const bool factorise = last_step > kRefactoriseAbove;
    if (factorise) std::fill(h_.begin(), h_.end(), Eigen::Matrix3d::Zero());
    step_.setZero();  // the gradient, until the solve turns it into the step
    for (size_t k = 0; k < links.size(); ++k) {
      const PoseGraphLink& l = links[k];
      const Pose2& a = poses[l.from];
      const Pose2& b = poses[l.to];
      const double c = std::cos(a.yaw), s = std::sin(a.yaw);
      const double dx = b.x - a.x, dy = b.y - a.y;
      // Residual: b in a's frame minus the link, and the heading disagreement.
      const Eigen::Vector3d e(c * dx + s * dy - l.step.forward_m, -s * dx + c * dy - l.step.left_m,
                              WrapAngle(b.yaw - a.yaw - l.step.yaw_rad));
      Eigen::Matrix3d ja, jb;          // d e / d a, d e / d b
      ja << -c, -s, -s * dx + c * dy,  //
          s, -c, -c * dx - s * dy,     //
          0, 0, -1;
      jb << c, s, 0,  //
          -s, c, 0,   //
          0, 0, 1;
      const Eigen::Vector3d w = l.weight * Eigen::Vector3d(1, 1, w_yaw);
      const int ends[2] = {l.from, l.to};
      const Eigen::Matrix3d* jacobians[2] = {&ja, &jb};
      for (int i = 0; i < 2; ++i) {
        if (ends[i] < fixed) continue;
        const Eigen::Matrix3d jw = jacobians[i]->transpose() * w.asDiagonal();
        step_.segment<3>(column(ends[i])).noalias() -= jw * e;
        for (int j = 0; j < 2 && factorise; ++j) {
          if (ends[j] < fixed) continue;
          const int block = blocks_[k][size_t(2 * i) + size_t(j)];
          h_[size_t(block)].noalias() += jw * *jacobians[j];
        }
      }
    }
    if (factorise) {
      for (const int d : diagonal_) h_[size_t(d)].diagonal().array() += kDamping;
      if (!factor_.Factorise(h_)) break;
    }
    factor_.Solve(step_);
    double largest = 0;
    for (int p = fixed; p < n; ++p) {
      const Eigen::Vector3d d = step_.segment<3>(column(p));
      Pose2& q = poses[p];
      q.x += d[0];
      q.y += d[1];
      q.yaw = WrapAngle(q.yaw + d[2]);
      largest = std::max(largest, d.cwiseAbs().maxCoeff());
    }
    if (largest < 1e-3) break;
    last_step = largest;
  }
  return it;
}

int OptimisePoseGraph(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations, int fixed,
                      double yaw_weight_m) {
  return PoseGraphSolver().Optimise(poses, links, iterations, fixed, yaw_weight_m);
}

}  // namespace lslam
