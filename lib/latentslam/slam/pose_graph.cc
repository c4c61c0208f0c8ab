#include "latentslam/slam/pose_graph.h"

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <cmath>

namespace lslam {

int OptimisePoseGraph(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations, int fixed,
                      double yaw_weight_m) {
  const int n = static_cast<int>(poses.size());
  fixed = std::clamp(fixed, 1, n);
  if (n <= fixed || links.empty()) return 0;
  // Unknowns: (x, y, yaw) of poses fixed..n-1.
  const int unknowns = 3 * (n - fixed);
  auto column = [fixed](int pose) { return 3 * (pose - fixed); };
  const double w_yaw = yaw_weight_m * yaw_weight_m;
  std::vector<Eigen::Triplet<double>> triplets;
  Eigen::VectorXd g(unknowns);
  Eigen::SparseMatrix<double> h(unknowns, unknowns);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> solver;
  int it = 0;
  while (it < iterations) {
    ++it;
    triplets.clear();
    g.setZero();
    for (const PoseGraphLink& l : links) {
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
        const Eigen::Matrix3d& ji = *jacobians[i];
        g.segment<3>(column(ends[i])) += ji.transpose() * w.asDiagonal() * e;
        for (int j = 0; j < 2; ++j) {
          if (ends[j] < fixed) continue;
          const Eigen::Matrix3d block = ji.transpose() * w.asDiagonal() * *jacobians[j];
          for (int r = 0; r < 3; ++r) {
            for (int q = 0; q < 3; ++q) triplets.emplace_back(column(ends[i]) + r, column(ends[j]) + q, block(r, q));
          }
        }
      }
    }
    // A pose no link reaches would leave the system singular; a tiny damping keeps it in place.
    for (int k = 0; k < unknowns; ++k) triplets.emplace_back(k, k, 1e-9);
    h.setFromTriplets(triplets.begin(), triplets.end());
    if (it == 1) solver.analyzePattern(h);
    solver.factorize(h);
    if (solver.info() != Eigen::Success) break;
    const Eigen::VectorXd step = solver.solve(-g);
    double largest = 0;
    for (int p = fixed; p < n; ++p) {
      Pose2& q = poses[p];
      q.x += step[column(p)];
      q.y += step[column(p) + 1];
      q.yaw = WrapAngle(q.yaw + step[column(p) + 2]);
      largest =
          std::max({largest, std::abs(step[column(p)]), std::abs(step[column(p) + 1]), std::abs(step[column(p) + 2])});
    }
    if (largest < 1e-3) break;
  }
  return it;
}

}  // namespace lslam
