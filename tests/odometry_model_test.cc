#include "latentslam/synth/odometry_model.h"

#include <gtest/gtest.h>

namespace lslam::synth {
namespace {

RouteOptions Loop() {
  RouteOptions r;
  r.waypoints = {{4.5, 13.5}, {4.5, 28.9}, {7.1, 28.9}, {7.1, 13.5}};
  return r;
}

OdometryModelOptions NoErrors() {
  OdometryModelOptions o;
  o.velocity_noise = o.velocity_scale = o.velocity_bias = 0;
  o.yaw_noise = o.yaw_drift = o.height_noise = 0;
  o.resets_per_minute = 0;
  return o;
}

// With noise, bias, drift and resets off, the estimate is the true track relative to take-off.
TEST(OdometryModelTest, WithoutErrorsIntegratesToGroundTruth) {
  FlightModel drone(Loop(), 1);
  const DroneState start = drone.state();
  OdometryModel odo(NoErrors(), start, 1);
  float worst = 0;
  for (int n = 0; n < 900; ++n) {
    drone.Step(0.1);
    const Eigen::Vector4f e = odo.Update(drone.state(), 0.1);
    const Eigen::Vector2f truth = drone.state().position.head<2>() - start.position.head<2>();
    worst = std::max(worst, (e.head<2>() - truth).norm());
    EXPECT_NEAR(e.z(), drone.state().position.z(), 1e-6f);
    EXPECT_NEAR(std::remainder(e.w() - drone.state().yaw, 6.2831853f), 0.0f, 1e-4f);
  }
  EXPECT_LT(worst, 2e-3f) << "after " << 900 * 0.1 << " s";
  EXPECT_EQ(odo.resets(), 0);
}

TEST(OdometryModelTest, ResetsJumpToTheOriginAndCarryOn) {
  OdometryModelOptions o = NoErrors();
  o.resets_per_minute = 6;
  o.min_reset_gap_s = 5;
  FlightModel drone(Loop(), 2);
  OdometryModel odo(o, drone.state(), 2);
  int resets_seen = 0;
  for (int n = 0; n < 1200; ++n) {
    drone.Step(0.1);
    const Eigen::Vector3f before = drone.state().position;
    const Eigen::Vector4f e = odo.Update(drone.state(), 0.1);
    if (odo.reset_this_frame()) {
      ++resets_seen;
      EXPECT_EQ(e.x(), 0.0f);
      EXPECT_EQ(e.y(), 0.0f);
      // And it carries on from there: the next step moves it by the true motion.
      drone.Step(0.1);
      const Eigen::Vector4f next = odo.Update(drone.state(), 0.1);
      if (!odo.reset_this_frame()) {
        EXPECT_NEAR(next.head<2>().norm(), (drone.state().position - before).head<2>().norm(), 1e-4f);
      }
    }
  }
  EXPECT_EQ(resets_seen, odo.resets());
  EXPECT_GE(resets_seen, 5);  // about 12 expected in 2 minutes at 6 per minute, 5 s apart
}

TEST(OdometryModelTest, NoiseMakesItDrift) {
  FlightModel drone(Loop(), 3);
  const DroneState start = drone.state();
  OdometryModelOptions o;
  o.resets_per_minute = 0;
  OdometryModel odo(o, start, 3);
  Eigen::Vector4f e;
  for (int n = 0; n < 900; ++n) {
    drone.Step(0.1);
    e = odo.Update(drone.state(), 0.1);
  }
  const float error = (e.head<2>() - (drone.state().position - start.position).head<2>()).norm();
  EXPECT_GT(error, 0.2f);
  EXPECT_LT(error, 15.0f);
}

}  // namespace
}  // namespace lslam::synth
