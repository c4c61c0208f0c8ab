#include "latentslam/slam/robust_pose_graph.h"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <memory>

namespace lslam {
namespace {

// One link's residual (b in a's frame minus the link, and the heading disagreement), scaled by
// the square root of its weight, with the Jacobians of pose_graph.cc.
class LinkCost final : public ceres::SizedCostFunction<3, 3, 3> {
 public:
  LinkCost(const Motion& step, double weight, double yaw_weight_m)
      : step_(step), sqrt_w_(std::sqrt(weight)), yaw_w_(yaw_weight_m) {}

  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const double* a = p[0];
    const double* b = p[1];
    const double c = std::cos(a[2]), s = std::sin(a[2]);
    const double dx = b[0] - a[0], dy = b[1] - a[1];
    const double scale[3] = {sqrt_w_, sqrt_w_, sqrt_w_ * yaw_w_};
    r[0] = scale[0] * (c * dx + s * dy - step_.forward_m);
    r[1] = scale[1] * (-s * dx + c * dy - step_.left_m);
    r[2] = scale[2] * WrapAngle(b[2] - a[2] - step_.yaw_rad);
    if (jacobians == nullptr) return true;
    const double ja[9] = {-c, -s, -s * dx + c * dy, s, -c, -c * dx - s * dy, 0, 0, -1};
    const double jb[9] = {c, s, 0, -s, c, 0, 0, 0, 1};
    for (int k = 0; k < 9; ++k) {
      if (jacobians[0] != nullptr) jacobians[0][k] = scale[k / 3] * ja[k];
      if (jacobians[1] != nullptr) jacobians[1][k] = scale[k / 3] * jb[k];
    }
    return true;
  }

 private:
  Motion step_;
  double sqrt_w_;
  double yaw_w_;
};

}  // namespace

int OptimisePoseGraphRobust(std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links, int iterations,
                            int fixed, double yaw_weight_m) {
  const int n = static_cast<int>(poses.size());
  fixed = std::clamp(fixed, 1, n);
  if (n <= fixed || links.empty() || iterations <= 0) return 0;
  std::vector<double> x(3 * static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) {
    x[3 * i] = poses[i].x, x[3 * i + 1] = poses[i].y, x[3 * i + 2] = poses[i].yaw;
  }
  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::TAKE_OWNERSHIP;
  problem_options.loss_function_ownership = ceres::TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  for (int i = 0; i < n; ++i) problem.AddParameterBlock(&x[3 * i], 3);
  for (const PoseGraphLink& l : links) {
    ceres::LossFunction* loss = l.robust_m > 0 ? new ceres::CauchyLoss(std::sqrt(l.weight) * l.robust_m) : nullptr;
    problem.AddResidualBlock(new LinkCost(l.step, l.weight, yaw_weight_m), loss, &x[3 * l.from], &x[3 * l.to]);
  }
  for (int i = 0; i < fixed; ++i) problem.SetParameterBlockConstant(&x[3 * i]);
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  options.max_num_iterations = iterations;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  // pose_graph.cc stops once no pose moves by 1 mm; Ceres's own tests say the same in relative terms.
  options.parameter_tolerance = 1e-6;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  for (int i = fixed; i < n; ++i) poses[i] = {x[3 * i], x[3 * i + 1], WrapAngle(x[3 * i + 2])};
  return static_cast<int>(summary.iterations.size());
}

}  // namespace lslam
