#include "latentslam/slam/dead_reckoning.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(DeadReckoningTest, IntegratesEstimatesAndBridgesAResetToTheOrigin) {
  DeadReckoning dr(OdometryOptions{});
  for (int i = 0; i <= 20; ++i) dr.Step({0.1 * i, 0.0, 0.0}, nullptr, 0);
  EXPECT_NEAR(dr.pose().x, 2.0, 1e-9);
  // Tracking lost: the estimate jumps back to the origin, then carries on from there.
  const OdometryStep reset = dr.Step({0.0, 0.0, 0.0}, nullptr, 0);
  EXPECT_TRUE(reset.reset);
  for (int i = 1; i <= 10; ++i) dr.Step({0.1 * i, 0.0, 0.0}, nullptr, 0);
  // Bridged still over the reset frame: 2.0 before it, then 1.0 more after it.
  EXPECT_NEAR(dr.pose().x, 3.0, 1e-9);
  EXPECT_NEAR(dr.pose().y, 0.0, 1e-9);
}

TEST(DeadReckoningTest, ActionsBridgePredictsTheMotionOfAFailedFrame) {
  OdometryOptions o;
  o.bridge = OdometryBridge::kActions;
  DeadReckoning dr(o);
  const float forward[4] = {0, 0.5f, 0, 0.5f};
  for (int i = 0; i <= 200; ++i) dr.Step({0.05 * i, 0.0, 0.0}, forward, 4);  // 0.05 m per frame
  const double before = dr.pose().x;
  const OdometryStep reset = dr.Step({0.0, 0.0, 0.0}, forward, 4);
  EXPECT_TRUE(reset.bridged);
  EXPECT_NEAR(dr.pose().x - before, 0.05, 0.01) << "the learnt command-to-motion map, not standing still";
}

}  // namespace
}  // namespace lslam
