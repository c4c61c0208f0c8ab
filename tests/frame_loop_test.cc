#include "latentslam/slam/frame_loop.h"

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "lab_fixture.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/source/flight_source.h"

namespace lslam {
namespace {

struct Rig {
  SlamConfig config = [] {
    SlamConfig c;
    c.view_cells.kind = ViewCellKind::kTemplate;
    c.odometry.max_step_m = 0;  // no plausibility limit: the test's motions are exact
    return c;
  }();
  SlamRuntime runtime{config, std::make_unique<TemplateViewCells>(config.view_cells.templates)};
  FrameLoop loop{runtime, config.visual_odometry};
};

Frame GrayFrame(int64_t index, double t) {
  Frame f;
  f.index = index;
  f.timestamp = t;
  f.rgb = cv::Mat(48, 64, CV_8UC3, cv::Scalar(90, 100, 110));
  return f;
}

TEST(FrameLoopTest, VelocityIsIntegratedOverTheTimeSinceTheLastFrame) {
  Rig rig;
  Frame f = GrayFrame(0, 10.0);
  f.velocity = Eigen::Vector3f(0.5f, -0.25f, 0.1f);
  EXPECT_DOUBLE_EQ(rig.loop.Process(f).odometry.motion.forward_m, 0.0);  // no time has passed yet
  f.index = 1;
  f.timestamp = 10.4;
  const Motion m = rig.loop.Process(f).odometry.motion;
  EXPECT_NEAR(m.forward_m, 0.2, 1e-6);
  EXPECT_NEAR(m.left_m, -0.1, 1e-6);
  EXPECT_NEAR(m.yaw_rad, 0.04, 1e-6);
}

TEST(FrameLoopTest, AbsoluteOdometryGivesTheMotionBetweenEstimates) {
  Rig rig;
  Frame f = GrayFrame(0, 0.0);
  f.odometry = Eigen::Vector4f(1, 2, 1, 0);
  rig.loop.Process(f);
  f.odometry = Eigen::Vector4f(1.3f, 2, 1, 0);
  f.timestamp = 0.1;
  const Motion m = rig.loop.Process(f).odometry.motion;
  EXPECT_NEAR(m.forward_m, 0.3, 1e-6);
  EXPECT_NEAR(m.left_m, 0.0, 1e-6);
}

TEST(FrameLoopTest, SkipsFirstFramesAndStopsAfterMaxFrames) {
  Rig rig;
  auto source = OpenFlightSource(testing::TinyLabFlight().string());
  std::vector<int64_t> seen;
  const FrameLoopStats s = RunFrameLoop(*source, rig.loop, {25, 40, false},
                                        [&](const Frame& f, const FrameResult&) { seen.push_back(f.index); });
  EXPECT_EQ(s.frames, 40);
  ASSERT_EQ(seen.size(), 40u);
  EXPECT_EQ(seen.front(), 25);
  EXPECT_EQ(seen.back(), 64);
  EXPECT_NEAR(s.budget_ms, 100.0, 1.0);  // the tiny preset flies at 10 frames/s
}

TEST(FrameLoopTest, MapsEveryFrameOfASource) {
  Rig rig;
  auto source = OpenFlightSource(testing::TinyLabFlight(testing::kTinyLabTwoLaps).string());
  int closures = 0;
  const FrameLoopStats s = RunFrameLoop(
      *source, rig.loop, {}, [&](const Frame&, const FrameResult& r) { closures += r.experience.loop_closure; });
  EXPECT_EQ(s.frames, testing::kTinyLabTwoLaps);
  EXPECT_EQ(s.overruns, 0);
  EXPECT_GT(closures, 0) << "the second lap comes back over the first";
}

// A safe stop: the flag (set here by the tenth frame's callback, in lslam-run by Ctrl-C) ends the
// loop before the next frame.
TEST(FrameLoopTest, StopsBeforeTheNextFrameWhenAsked) {
  Rig rig;
  auto source = OpenFlightSource(testing::TinyLabFlight().string());
  std::atomic<bool> stop{false};
  int seen = 0;
  const FrameLoopStats s = RunFrameLoop(*source, rig.loop, {0, 0, false, &stop}, [&](const Frame&, const FrameResult&) {
    if (++seen == 10) stop = true;
  });
  EXPECT_EQ(s.frames, 10);
  EXPECT_EQ(seen, 10);
  EXPECT_TRUE(s.stopped);
  const FrameLoopStats all = RunFrameLoop(*source, rig.loop, {}, [](const Frame&, const FrameResult&) {});
  EXPECT_FALSE(all.stopped);
  EXPECT_EQ(all.frames, 300 - 10) << "the source goes on where the stop left it";
}

}  // namespace
}  // namespace lslam
