#include "latentslam/slam/stamp_sync.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

Frame At(double t) {
  Frame f;
  f.timestamp = t;
  return f;
}

Eigen::Vector4f Pose(float x) { return {x, 0, 1, 0}; }

// An image waits until odometry stamped at or after it arrives, then takes the nearest.
TEST(StampSyncTest, PairsEachImageWithTheNearestOdometry) {
  StampSync sync({0.05, 0.5});
  sync.AddOdometry(0.00, Pose(0));
  sync.AddOdometry(0.09, Pose(9));
  EXPECT_TRUE(sync.AddImage(At(0.10)));
  EXPECT_TRUE(sync.Ready().empty()) << "0.11 could still come, nearer than 0.09";
  sync.AddOdometry(0.12, Pose(12));
  const auto ready = sync.Ready();
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_FLOAT_EQ((*ready[0].odometry)[0], 9) << "0.09 is 10 ms away, 0.12 is 20 ms";
  EXPECT_EQ(sync.stats().paired, 1);
}

TEST(StampSyncTest, DropsStaleAndOutOfOrderStampsAndCountsThem) {
  StampSync sync({0.05, 0.5});
  EXPECT_TRUE(sync.AddOdometry(1.0, Pose(1)));
  EXPECT_FALSE(sync.AddOdometry(1.0, Pose(2)));  // repeated
  EXPECT_FALSE(sync.AddOdometry(0.5, Pose(3)));  // backwards
  EXPECT_TRUE(sync.AddImage(At(1.0)));
  EXPECT_FALSE(sync.AddImage(At(0.9)));
  EXPECT_FALSE(sync.AddImage(At(1.0)));
  EXPECT_EQ(sync.stats().stale_odometry, 2);
  EXPECT_EQ(sync.stats().stale_images, 2);
  EXPECT_EQ(sync.stats().images, 3);
  EXPECT_EQ(sync.Ready().size(), 1u);
}

// No odometry within the tolerance: the image is dropped (counted), never mapped with a far pose;
// an image the odometry never catches up with is decided once newer images are max_wait_s on.
TEST(StampSyncTest, DropsImagesWithNoOdometryNearEnough) {
  StampSync sync({0.05, 0.5});
  sync.AddOdometry(0.0, Pose(0));
  sync.AddImage(At(0.2));
  sync.AddImage(At(0.4));
  EXPECT_TRUE(sync.Ready().empty());
  sync.AddImage(At(0.8));  // 0.2 is now 0.6 s behind: decided, unpaired
  EXPECT_TRUE(sync.Ready().empty());
  EXPECT_EQ(sync.stats().unpaired, 1);
  EXPECT_EQ(sync.waiting(), 2u);
  sync.AddOdometry(0.81, Pose(81));
  const auto ready = sync.Ready();  // 0.4 has nothing within 50 ms; 0.8 has 0.81
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_DOUBLE_EQ(ready[0].timestamp, 0.8);
  EXPECT_EQ(sync.stats().unpaired, 2);
  sync.AddImage(At(0.9));
  EXPECT_TRUE(sync.Flush().empty()) << "0.81 is 90 ms from 0.9";
  EXPECT_EQ(sync.stats().unpaired, 3);
}

// Odometry with no images to pair is not kept for ever: history_s of it behind the newest.
TEST(StampSyncTest, KeepsOnlyItsHistoryOfOdometry) {
  StampSync sync({0.05, 0.5, 1.0});
  for (int i = 0; i <= 400; ++i) sync.AddOdometry(i * 0.01, Pose(float(i)));  // 0 ... 4 s
  sync.AddImage(At(2.9));  // needs the odometry of 2.9, 1.1 s behind: forgotten
  sync.AddImage(At(3.5));
  const auto ready = sync.Ready();
  ASSERT_EQ(ready.size(), 1u);
  EXPECT_DOUBLE_EQ(ready[0].timestamp, 3.5);
  EXPECT_FLOAT_EQ((*ready[0].odometry)[0], 350);
  EXPECT_EQ(sync.stats().unpaired, 1);
}

}  // namespace
}  // namespace lslam
