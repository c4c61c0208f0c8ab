#include "latentslam/slam/odometry_filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace lslam {
namespace {

// A gently curving flight at 0.1 m per frame, with some sideways drift.
std::vector<Pose2> TruePath(int frames) {
  std::vector<Pose2> path{{2.0, -1.0, 0.3}};
  for (int i = 1; i < frames; ++i) {
    path.push_back(Apply(path.back(), {0.1, 0.01 * std::sin(0.1 * i), 0.03}));
  }
  return path;
}

// The flight controller's view of it: from frame `resets[k]` on, its origin is where the
// platform was at that frame (heading kept, or zeroed too when `zero_yaw`).
std::vector<Pose2> WithResets(const std::vector<Pose2>& truth, const std::vector<int>& resets, bool zero_yaw) {
  std::vector<Pose2> out;
  Pose2 origin{0, 0, 0};
  size_t next = 0;
  for (int i = 0; i < static_cast<int>(truth.size()); ++i) {
    if (next < resets.size() && resets[next] == i) {
      origin = truth[i];
      if (!zero_yaw) origin.yaw = 0;  // only the position restarts
      ++next;
    }
    // The truth expressed in a frame at `origin` (rotated by origin.yaw when yaw restarts).
    const Motion rel = Between({origin.x, origin.y, origin.yaw}, truth[i]);
    out.push_back({rel.forward_m, rel.left_m, zero_yaw ? rel.yaw_rad : truth[i].yaw});
  }
  return out;
}

// Integrates the filter's motions from the true start.
struct Filtered {
  std::vector<Pose2> path;
  std::vector<OdometryStep> steps;
};
Filtered Integrate(const OdometryOptions& o, const std::vector<Pose2>& estimates, const std::vector<Pose2>& truth) {
  OdometryFilter filter(o);
  Filtered run;
  Pose2 p = truth[0];
  for (size_t i = 0; i < estimates.size(); ++i) {
    const Motion predicted = i ? Between(truth[i - 1], truth[i]) : Motion{};
    run.steps.push_back(filter.Step(estimates[i], predicted));
    p = Apply(p, run.steps.back().motion);
    run.path.push_back(p);
  }
  return run;
}

double Error(const Pose2& a, const Pose2& b) { return std::hypot(a.x - b.x, a.y - b.y); }

TEST(OdometryFilterTest, CleanEstimateIntegratesExactly) {
  const auto truth = TruePath(80);
  const Filtered run = Integrate(OdometryOptions{}, truth, truth);
  for (size_t i = 0; i < truth.size(); ++i) {
    EXPECT_LT(Error(run.path[i], truth[i]), 1e-9) << i;
    EXPECT_FALSE(run.steps[i].bridged) << i;
  }
  EXPECT_NEAR(run.steps[5].motion.forward_m, 0.1, 1e-12);
  EXPECT_NEAR(run.steps[5].motion.yaw_rad, 0.03, 1e-12);
}

TEST(OdometryFilterTest, TwoResetsAreBridgedNotTeleported) {
  const auto truth = TruePath(120);
  for (bool zero_yaw : {false, true}) {
    const auto estimates = WithResets(truth, {40, 85}, zero_yaw);
    // The raw estimate teleports: at frame 40 it claims the origin, metres from the truth.
    ASSERT_GT(Error(estimates[40], truth[40]), 2.0);

    OdometryOptions still;
    const Filtered a = Integrate(still, estimates, truth);
    for (size_t i = 0; i < truth.size(); ++i) {
      const bool reset_frame = i == 40 || i == 85;
      EXPECT_EQ(a.steps[i].reset, reset_frame) << i;
      EXPECT_EQ(a.steps[i].bridged, reset_frame) << i;
    }
    // Two frames of 0.1 m were bridged with no motion: the path ends within a few of those.
    EXPECT_LT(Error(a.path.back(), truth.back()), 0.5) << zero_yaw;
    EXPECT_GT(Error(a.path.back(), truth.back()), 1e-3) << zero_yaw;

    OdometryOptions actions;
    actions.bridge = OdometryBridge::kActions;
    const Filtered b = Integrate(actions, estimates, truth);  // predicted = the true motion here
    for (size_t i = 0; i < truth.size(); ++i) EXPECT_LT(Error(b.path[i], truth[i]), 1e-9) << i;
  }
}

TEST(OdometryFilterTest, SpikeIsRejectedAndTheMotionRecovered) {
  const auto truth = TruePath(60);
  auto estimates = truth;
  estimates[30].x += 3.0;  // one frame 3 m off
  const Filtered run = Integrate(OdometryOptions{}, estimates, truth);
  EXPECT_TRUE(run.steps[30].jump);
  EXPECT_TRUE(run.steps[30].bridged);
  EXPECT_FALSE(run.steps[30].reset);
  EXPECT_FALSE(run.steps[31].bridged);
  EXPECT_LT(Error(run.path[30], truth[29]), 1e-9);  // held still over the spike
  // The next frame hands out the two frames' motion: back on the true path exactly.
  for (size_t i = 31; i < truth.size(); ++i) EXPECT_LT(Error(run.path[i], truth[i]), 1e-9) << i;
}

TEST(OdometryFilterTest, LastingJumpIsAdoptedAfterOneFrame) {
  const auto truth = TruePath(60);
  auto estimates = truth;
  for (size_t i = 30; i < estimates.size(); ++i) estimates[i].y += 2.0;  // shifted for good
  const Filtered run = Integrate(OdometryOptions{}, estimates, truth);
  EXPECT_TRUE(run.steps[30].jump);
  for (size_t i = 31; i < truth.size(); ++i) EXPECT_FALSE(run.steps[i].bridged) << i;
  // Only frame 30's 0.1 m is missing.
  EXPECT_NEAR(Error(run.path.back(), truth.back()), 0.1, 0.02);
}

TEST(OdometryFilterTest, SlowFlightNearTheOriginIsNoReset) {
  OdometryFilter filter(OdometryOptions{});
  // Creeping towards and past the origin in 2 cm steps (inside reset_radius_m = 5 cm).
  for (int i = 0; i <= 10; ++i) {
    const OdometryStep s = filter.Step({-0.1 + 0.02 * i, 0.001, 0});
    EXPECT_FALSE(s.bridged) << i;
    if (i > 0) {
      EXPECT_NEAR(s.motion.forward_m, 0.02, 1e-12) << i;
    }
  }
}

}  // namespace
}  // namespace lslam
