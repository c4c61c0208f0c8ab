#include "latentslam/slam/motion.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(MotionTest, WrapAngleIntoMinusPiToPi) {
  EXPECT_NEAR(WrapAngle(0.5), 0.5, 1e-12);
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(9 * kPi + 0.25), -kPi + 0.25, 1e-9);
}

TEST(MotionTest, ApplyMovesInTheBodyFrame) {
  const Pose2 p = Apply({1, 2, kPi / 2}, {1.0, 0.5, 0.25});  // facing +y: forward is +y
  EXPECT_NEAR(p.x, 0.5, 1e-12);
  EXPECT_NEAR(p.y, 3.0, 1e-12);
  EXPECT_NEAR(p.yaw, kPi / 2 + 0.25, 1e-12);
}

TEST(MotionTest, BetweenComposeAndInverseAgree) {
  const Pose2 a{1, -2, 2.5}, b{-3, 0.5, -2.9};
  const Motion m = Between(a, b);
  const Pose2 c = Apply(a, m);
  EXPECT_NEAR(c.x, b.x, 1e-12);
  EXPECT_NEAR(c.y, b.y, 1e-12);
  EXPECT_NEAR(WrapAngle(c.yaw - b.yaw), 0, 1e-12);
  const Motion n{0.3, -0.2, 1.1};
  const Pose2 twice = Apply(Apply(a, m), n), once = Apply(a, Compose(m, n));
  EXPECT_NEAR(twice.x, once.x, 1e-12);
  EXPECT_NEAR(twice.y, once.y, 1e-12);
  const Motion none = Compose(m, Inverse(m));
  EXPECT_NEAR(none.forward_m, 0, 1e-12);
  EXPECT_NEAR(none.left_m, 0, 1e-12);
  EXPECT_NEAR(none.yaw_rad, 0, 1e-12);
}

}  // namespace
}  // namespace lslam
