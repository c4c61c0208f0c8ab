#include "latentslam/synth/flight_model.h"

#include <gtest/gtest.h>

#include <cmath>

#include "latentslam/synth/synth_config.h"

namespace lslam::synth {
namespace {

struct Track {
  std::vector<DroneState> states;
  std::vector<DroneCommand> commands;
};

Track Fly(const SynthConfig& c) {
  FlightModel drone(c.route, c.seed);
  Track t;
  for (int n = 0; n < c.frames; ++n) {
    t.states.push_back(drone.state());
    t.commands.push_back(drone.Step(1.0 / c.frame_rate_hz));
  }
  return t;
}

SynthConfig Preset(const std::string& name) { return config::Load<SynthConfig>(PresetPath(name).string()); }

TEST(FlightModelTest, FliesLikeTheLabDrone) {
  const SynthConfig c = Preset("lab-test");
  const Track t = Fly(c);
  float vmax = 0, zmin = 1e9f, zmax = -1e9f;
  double cruise_sum = 0;
  int cruise_n = 0;
  for (const auto& s : t.states) {
    const float v = s.velocity.head<2>().norm();
    vmax = std::max(vmax, v);
    if (v > 0.3f) {
      cruise_sum += v;
      ++cruise_n;
    }
    zmin = std::min(zmin, s.position.z());
    zmax = std::max(zmax, s.position.z());
  }
  EXPECT_LE(vmax, 1.1f * float(c.route.speed));
  EXPECT_GT(cruise_sum / cruise_n, 0.5);
  EXPECT_GE(zmin, 0.75f);  // the height varies within about 0.8 ... 1.8 m
  EXPECT_LE(zmax, 1.85f);
  EXPECT_GT(zmax - zmin, 0.5f);
}

// The commands carry the motion: yaw command follows the turning, pitch the acceleration.
TEST(FlightModelTest, ActionsCarryTheMotion) {
  const Track t = Fly(Preset("lab-test"));
  int yaw_agree = 0, yaw_turning = 0;
  for (size_t n = 1; n + 1 < t.states.size(); ++n) {
    const float rate = std::remainder(t.states[n + 1].yaw - t.states[n].yaw, 6.2831853f) / 0.1f;
    if (std::fabs(rate) > 0.2f) {
      ++yaw_turning;
      yaw_agree += (rate > 0) == (t.commands[n].yaw > 0);
    }
  }
  ASSERT_GT(yaw_turning, 30);
  EXPECT_GT(double(yaw_agree) / yaw_turning, 0.9);
  for (const auto& c : t.commands) {
    EXPECT_LE(std::fabs(c.yaw), 1.0f);
    EXPECT_LE(std::fabs(c.pitch), 1.0f);
    EXPECT_LE(std::fabs(c.roll), 1.0f);
    EXPECT_GE(c.thrust, 0.0f);
    EXPECT_LE(c.thrust, 1.0f);
  }
}

// Counts separate passes (at least `gap` frames apart) within 1 m of `p`, and how many of them
// share a heading (within 45 degrees) with an earlier pass.
struct Passes {
  int total = 0, same_heading = 0;
};
Passes CountPasses(const Track& t, Eigen::Vector2f p, int gap) {
  Passes out;
  std::vector<float> headings;
  int last = -gap;
  for (int n = 0; n < int(t.states.size()); ++n) {
    if ((t.states[size_t(n)].position.head<2>() - p).norm() > 1.0f) continue;
    if (n - last >= gap) {
      const float yaw = t.states[size_t(n)].yaw;
      for (float h : headings) {
        if (std::fabs(std::remainder(yaw - h, 6.2831853f)) < 0.785f) {
          ++out.same_heading;
          break;
        }
      }
      headings.push_back(yaw);
      ++out.total;
    }
    last = n;
  }
  return out;
}

// The test flight really revisits places: loops through three aisles, passing the middle of two
// of them again in the same direction (what loop closure needs) and one in both directions.
TEST(FlightModelTest, TestFlightRevisitsAisles) {
  const Track t = Fly(Preset("lab-test"));
  const Passes left = CountPasses(t, {1.4f, 21.0f}, 100);
  const Passes a1 = CountPasses(t, {4.5f, 21.0f}, 100);
  const Passes a2 = CountPasses(t, {7.1f, 21.0f}, 100);
  EXPECT_GE(left.total, 1);
  EXPECT_GE(a1.total, 3);
  EXPECT_GE(a1.same_heading, 1);
  EXPECT_GE(a2.total, 2);
  EXPECT_GE(a2.same_heading, 1);
}

}  // namespace
}  // namespace lslam::synth
