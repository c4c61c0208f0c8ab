#include "latentslam/slam/robust_pose_graph.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace lslam {
namespace {

// A 4 m square flown in 1 m steps (16 poses), turning left at each corner; odometry links between
// consecutive poses overstate each step by 10 % and a true closure 15 -> 0 says where the start is.
struct Square {
  std::vector<Pose2> truth{Pose2{}};
  std::vector<PoseGraphLink> links;
  Square() {
    for (int i = 1; i < 16; ++i) truth.push_back(Apply(truth.back(), {1.0, 0.0, i % 4 == 0 ? kPi / 2 : 0.0}));
    for (int i = 1; i < 16; ++i) {
      PoseGraphLink l{i - 1, i, Between(truth[i - 1], truth[i])};
      l.step.forward_m *= 1.1;
      links.push_back(l);
    }
    links.push_back({15, 0, Between(truth[15], truth[0])});
  }
  // Dead reckoning along the odometry links.
  std::vector<Pose2> Reckoned() const {
    std::vector<Pose2> poses{Pose2{}};
    for (int l = 0; l < 15; ++l) poses.push_back(Apply(poses.back(), links[size_t(l)].step));
    return poses;
  }
};

// RMS distance (m) between two fits of the square's poses.
double Rms(const std::vector<Pose2>& a, const std::vector<Pose2>& b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += std::pow(a[i].x - b[i].x, 2) + std::pow(a[i].y - b[i].y, 2);
  return std::sqrt(sum / double(a.size()));
}

// Without robust losses both solvers minimise the same sum of squares from the same start: Ceres
// reaches Gauss-Newton's fit (pose_graph.cc stops once no pose moves by 1 mm, so the two agree
// to that).
TEST(RobustPoseGraphTest, WithoutRobustLossesItFitsAsGaussNewton) {
  const Square sq;
  std::vector<Pose2> reference = sq.Reckoned(), ceres = sq.Reckoned();
  OptimisePoseGraph(reference, sq.links, 20);
  EXPECT_GT(OptimisePoseGraphRobust(ceres, sq.links, 50), 0);
  for (size_t i = 0; i < reference.size(); ++i) {
    EXPECT_NEAR(ceres[i].x, reference[i].x, 1e-3) << i;
    EXPECT_NEAR(ceres[i].y, reference[i].y, 1e-3) << i;
    EXPECT_NEAR(WrapAngle(ceres[i].yaw - reference[i].yaw), 0, 1e-3) << i;
  }
  EXPECT_EQ(ceres[0].x, 0) << "pose 0 is fixed";
  EXPECT_EQ(ceres[0].yaw, 0);
}

// A false closure besides the true one, both weighed as closures of 0.1 m (weight 10): it says
// pose 10 (on the far side) is where pose 2 is, 4 m away. Counted as squares it pulls the two
// sides together, far from the fit without it. With a robust loss of 0.1 m its pull is at most
// w L^2 / e = 10 x 0.01 / 4 = 0.025 (Cauchy's influence), against the loop's stiffness between the
// two poses of 1/8 + 1/8 (two chains of eight unit links): it moves them by about 0.1 m; the true
// closure, 0.1 m off at the start, keeps half its weight or more and still closes the loop.
TEST(RobustPoseGraphTest, ARobustLossTurnsDownAClosureTheGraphContradicts) {
  Square sq;
  sq.links.back().weight = 10.0;
  std::vector<Pose2> clean = sq.Reckoned();
  OptimisePoseGraphRobust(clean, sq.links, 50);
  sq.links.push_back({10, 2, Motion{}, 10.0});
  std::vector<Pose2> squares = sq.Reckoned();
  OptimisePoseGraphRobust(squares, sq.links, 50);
  for (size_t l = 15; l < sq.links.size(); ++l) sq.links[l].robust_m = 0.1;  // the solve must tell them apart
  std::vector<Pose2> robust = sq.Reckoned();
  OptimisePoseGraphRobust(robust, sq.links, 50);
  EXPECT_GT(Rms(squares, clean), 1.0) << "the false closure drags the squares' fit";
  EXPECT_LT(Rms(robust, clean), 0.15) << "squares " << Rms(squares, clean) << " m off the clean fit";
  const Motion left = Between(robust[10], robust[2]);
  EXPECT_GT(std::hypot(left.forward_m, left.left_m), 3.5) << "the false closure is left unsatisfied";
  const Motion start = Between(robust[15], robust[0]);
  const Motion said = sq.links[15].step;
  EXPECT_LT(std::hypot(start.forward_m - said.forward_m, start.left_m - said.left_m), 0.1) << "the true one holds";
}

}  // namespace
}  // namespace lslam
