#include "latentslam/slam/map_track.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

namespace lslam {
namespace {

std::vector<Experience> TwoExperiences() {
  std::vector<Experience> e(2);
  e[0].pose = {0, 0, 0};
  e[1].pose = {1, 2, M_PI / 2};  // facing +y
  return e;
}

// A frame's place on the map is its experience's pose moved by the odometry since it, in the
// experience's own frame: 1 m ahead of an experience facing +y is 1 m further along y.
TEST(MapTrackTest, AFrameIsItsExperiencesPoseMovedByTheOdometrySinceIt) {
  const std::vector<Pose2> track = FinalMapTrack(TwoExperiences(), {0, 1, 1}, {{0.5, 0, 0}, {0, 0, 0}, {1, 0, 0.3}});
  ASSERT_EQ(track.size(), 3u);
  EXPECT_DOUBLE_EQ(track[0].x, 0.5);
  EXPECT_DOUBLE_EQ(track[1].x, 1);
  EXPECT_DOUBLE_EQ(track[1].y, 2);
  EXPECT_NEAR(track[2].x, 1, 1e-12);
  EXPECT_NEAR(track[2].y, 3, 1e-12);
  EXPECT_NEAR(track[2].yaw, M_PI / 2 + 0.3, 1e-12);
  const auto xy = Positions(track);
  EXPECT_EQ(xy[2], Eigen::Vector2d(track[2].x, track[2].y));
}

// When the map relaxes, the frames move with their experience.
TEST(MapTrackTest, FramesMoveWithTheirExperienceWhenTheMapRelaxes) {
  std::vector<Experience> e = TwoExperiences();
  const Pose2 before = FinalMapTrack(e, {1}, {{1, 0, 0}})[0];
  e[1].pose.x += 0.25;
  const Pose2 after = FinalMapTrack(e, {1}, {{1, 0, 0}})[0];
  EXPECT_NEAR(after.x - before.x, 0.25, 1e-12);
  EXPECT_NEAR(after.y, before.y, 1e-12);
}

TEST(MapTrackTest, AFrameAtNoExperienceOrMismatchedListsThrow) {
  EXPECT_THROW(FinalMapTrack(TwoExperiences(), {2}, {{0, 0, 0}}), std::out_of_range);
  EXPECT_THROW(FinalMapTrack(TwoExperiences(), {-1}, {{0, 0, 0}}), std::out_of_range);
  EXPECT_THROW(FinalMapTrack(TwoExperiences(), {0, 1}, {{0, 0, 0}}), std::invalid_argument);
}

}  // namespace
}  // namespace lslam
