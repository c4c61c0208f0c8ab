#include "latentslam/slam/pose_graph.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace lslam {
namespace {

// A 4 m square flown in 1 m steps (16 poses), turning left at each corner, its heading crossing
// +-pi on the fourth side; links between consecutive poses and one closing 15 -> 0.
struct Square {
  std::vector<Pose2> truth{Pose2{}};
  std::vector<PoseGraphLink> links;
  Square() {
    for (int i = 1; i < 16; ++i) truth.push_back(Apply(truth.back(), {1.0, 0.0, i % 4 == 0 ? kPi / 2 : 0.0}));
    for (int i = 1; i < 16; ++i) links.push_back({i - 1, i, Between(truth[i - 1], truth[i])});
    links.push_back({15, 0, Between(truth[15], truth[0])});
  }
};

// The largest disagreement (m) of a link with the poses.
double WorstLink(const std::vector<Pose2>& poses, const std::vector<PoseGraphLink>& links) {
  double worst = 0;
  for (const PoseGraphLink& l : links) {
    const Motion m = Between(poses[l.from], poses[l.to]);
    worst = std::max(worst, std::hypot(m.forward_m - l.step.forward_m, m.left_m - l.step.left_m));
  }
  return worst;
}

TEST(PoseGraphTest, ExactLinksGiveBackTheTruth) {
  const Square sq;
  std::vector<Pose2> poses = sq.truth;
  for (size_t i = 1; i < poses.size(); ++i) {  // a drift that grows along the loop
    const double k = static_cast<double>(i);
    poses[i].x += 0.3 * k;
    poses[i].y -= 0.1 * k;
    poses[i].yaw = WrapAngle(poses[i].yaw + 0.05 * k);
  }
  const int iterations = OptimisePoseGraph(poses, sq.links, 20);
  EXPECT_LT(iterations, 20) << "it converges";
  for (size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(poses[i].x, sq.truth[i].x, 1e-6) << i;
    EXPECT_NEAR(poses[i].y, sq.truth[i].y, 1e-6) << i;
    EXPECT_NEAR(WrapAngle(poses[i].yaw - sq.truth[i].yaw), 0, 1e-6) << i;
  }
}

// Odometry that overstates each step by 10 % (the closing link does not): the open loop ends
// 1.1 m from the start where its closing link says 1 m, and that one link carries the whole
// disagreement. Least squares spreads it over every link's position and heading: no link is left
// more than 1 cm or 0.01 rad off (the worst measured: 1.4 mm).
TEST(PoseGraphTest, AClosureSpreadsTheErrorRoundTheLoop) {
  Square sq;
  for (size_t l = 0; l + 1 < sq.links.size(); ++l) sq.links[l].step.forward_m *= 1.1;
  std::vector<Pose2> poses{Pose2{}};
  for (size_t l = 0; l + 1 < sq.links.size(); ++l) poses.push_back(Apply(poses.back(), sq.links[l].step));
  EXPECT_NEAR(WorstLink(poses, sq.links), 0.1, 1e-9);
  OptimisePoseGraph(poses, sq.links, 20);
  EXPECT_LT(WorstLink(poses, sq.links), 0.01);
  for (const PoseGraphLink& l : sq.links) {
    EXPECT_LT(std::abs(WrapAngle(Between(poses[l.from], poses[l.to]).yaw_rad - l.step.yaw_rad)), 0.01) << l.from;
  }
}

// The same loop with the closing link weighted down: the loop keeps more of its odometry and the
// closing link is left with part of the 0.1 m (measured: 0.048 m at weight 0.01; the odometry
// links take the rest mostly as small turns, which cost little), where at weight 1 it keeps none.
TEST(PoseGraphTest, AWeakClosureBendsTheLoopLess) {
  for (const double w : {1.0, 0.01}) {
    Square sq;
    for (size_t l = 0; l + 1 < sq.links.size(); ++l) sq.links[l].step.forward_m *= 1.1;
    sq.links.back().weight = w;
    std::vector<Pose2> poses{Pose2{}};
    for (size_t l = 0; l + 1 < sq.links.size(); ++l) poses.push_back(Apply(poses.back(), sq.links[l].step));
    OptimisePoseGraph(poses, sq.links, 20);
    const PoseGraphLink& closing = sq.links.back();
    const Motion m = Between(poses[closing.from], poses[closing.to]);
    const double left = std::hypot(m.forward_m - closing.step.forward_m, m.left_m - closing.step.left_m);
    if (w == 1.0) {
      EXPECT_LT(left, 0.01);
    } else {
      EXPECT_GT(left, 0.04);
    }
  }
}

TEST(PoseGraphTest, FixedPosesAndUnlinkedPosesStay) {
  const Square sq;
  std::vector<Pose2> poses = sq.truth;
  poses[5].x += 1.0;
  poses[6].y += 1.0;
  poses.push_back({7, 7, 1});  // reached by no link
  OptimisePoseGraph(poses, sq.links, 20, /*fixed=*/6);
  EXPECT_NEAR(poses[5].x, sq.truth[5].x + 1.0, 1e-12) << "below `fixed`: anchored";
  EXPECT_NEAR(poses[16].x, 7, 1e-9);
  EXPECT_NEAR(poses[16].y, 7, 1e-9);
  EXPECT_NEAR(poses[16].yaw, 1, 1e-9);
  // Pose 6 moves to agree with its neighbours, which hold 5 where it was put.
  EXPECT_NEAR(Between(poses[5], poses[6]).forward_m, 1.0, 0.5);
  EXPECT_EQ(OptimisePoseGraph(poses, {}, 20), 0) << "no links, nothing to do";
}

// A map keeps one solver for every closure, its graph growing in between: each solve must give
// what a fresh solver gives, bit for bit, whatever the one before left in its buffers.
TEST(PoseGraphTest, ASolverReusedOnOtherGraphsGivesWhatAFreshOneGives) {
  PoseGraphSolver reused;
  for (const int laps : {3, 1, 2}) {
    for (const int fixed : {1, 6}) {
      Square sq;
      std::vector<PoseGraphLink> links;
      std::vector<Pose2> start{Pose2{}};
      for (int lap = 0; lap < laps; ++lap) {  // laps of the square, 10 % long, closing each lap
        for (size_t l = 0; l + 1 < sq.links.size(); ++l) {
          const int to = int(start.size());
          links.push_back({to - 1, to, sq.links[l].step});
          links.back().step.forward_m *= 1.1;
          start.push_back(Apply(start.back(), links.back().step));
        }
        links.push_back({int(start.size()) - 1, 16 * lap, sq.links.back().step});
      }
      std::vector<Pose2> a = start, b = start;
      const int ia = reused.Optimise(a, links, 20, fixed);
      const int ib = OptimisePoseGraph(b, links, 20, fixed);
      EXPECT_EQ(ia, ib);
      for (size_t i = 0; i < a.size(); ++i) {
        EXPECT_EQ(a[i].x, b[i].x) << laps << " laps, pose " << i;
        EXPECT_EQ(a[i].y, b[i].y) << laps << " laps, pose " << i;
        EXPECT_EQ(a[i].yaw, b[i].yaw) << laps << " laps, pose " << i;
      }
      EXPECT_LT(WorstLink(a, links), 0.05) << "and it is a fit";
    }
  }
}

}  // namespace
}  // namespace lslam
