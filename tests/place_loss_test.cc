// The place loss (train/latentslam/train/place_loss.h): which frames the odometry calls one place
// and which apart, the loss's value on descriptors with known distances, and the sampler's pairs.
#include "latentslam/train/place_loss.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "latentslam/train/sequence_data.h"

namespace lslam::train {
namespace {

PlaceFrame At(size_t flight, double t, double x, double y, double yaw_deg) {
  return {flight, t, Pose2{x, y, yaw_deg * M_PI / 180.0}};
}

TEST(PlaceLossTest, OnePlaceIsNearInPoseAndApartInTime) {
  const PlaceOptions o;  // 0.5 m, 30 degrees, 10 s apart; apart beyond 3 m
  const PlaceFrame a = At(0, 0, 1, 1, 0);
  EXPECT_EQ(Classify(a, At(0, 20, 1.4, 1, 25), o), PlacePair::kSame);
  EXPECT_EQ(Classify(a, At(0, 5, 1.4, 1, 25), o), PlacePair::kNone) << "seen 5 s apart: the same pass";
  EXPECT_EQ(Classify(a, At(0, 20, 1.4, 1, 40), o), PlacePair::kNone) << "turned 40 degrees";
  EXPECT_EQ(Classify(a, At(0, 20, 1.6, 1, 0), o), PlacePair::kNone) << "0.6 m: neither one place nor apart";
  EXPECT_EQ(Classify(a, At(0, 2, 4.5, 1, 0), o), PlacePair::kApart) << "3.5 m, whenever";
  EXPECT_EQ(Classify(a, At(1, 20, 1, 1, 0), o), PlacePair::kNone) << "another flight's odometry";
  EXPECT_EQ(Classify(a, At(1, 20, 9, 1, 0), o), PlacePair::kNone);
  EXPECT_EQ(Classify(a, PlaceFrame{0, 20, std::nullopt}, o), PlacePair::kNone) << "no odometry";
  EXPECT_EQ(Classify(At(0, 0, 0, 0, 179), At(0, 20, 0, 0, -179), o), PlacePair::kSame) << "2 degrees across +-180";
}

TEST(PlaceLossTest, DeadReckoningBridgesAResetAndStillOdometryIsNone) {
  // 0.1 m per frame along x; at frame 11 the estimate resets to the origin and carries on.
  std::vector<float> odometry;
  std::vector<double> stamps;
  for (int i = 0; i <= 20; ++i) {
    const float x = i <= 10 ? 0.1f * float(i) : 0.1f * float(i - 11);
    odometry.insert(odometry.end(), {x, 0, 1, 0});
    stamps.push_back(i);
  }
  const PlaceTrack t = DeadReckonedTrack(3, stamps, odometry.data(), 21);
  ASSERT_EQ(t.poses.size(), 21u);
  EXPECT_EQ(t.frame(20).flight, 3u);
  EXPECT_NEAR(t.poses[10].x, 1.0, 1e-6);
  EXPECT_NEAR(t.poses[11].x, 1.0, 1e-6) << "the reset frame is bridged still";
  EXPECT_NEAR(t.poses[20].x, 1.9, 1e-6) << "and the motion after it carries on from there";

  const std::vector<float> zeros(4 * 21, 0.f);
  EXPECT_TRUE(DeadReckonedTrack(0, stamps, zeros.data(), 21).poses.empty());
  EXPECT_TRUE(DeadReckonedTrack(0, stamps, nullptr, 21).poses.empty());
}

// Two laps of 30 places 1 m apart, one frame a second: frame k and k + 30 are one place, and no
// two frames of one lap are (1 m > 0.5 m).
PlaceTrack TwoLaps() {
  PlaceTrack t;
  for (int i = 0; i < 60; ++i) {
    t.timestamps.push_back(i);
    t.poses.push_back({double(i % 30), 0, 0});
  }
  return t;
}

TEST(PlaceLossTest, SamePlaceFramesAreTheOtherLaps) {
  const auto same = SamePlaceFrames(TwoLaps(), PlaceOptions{});
  ASSERT_EQ(same.size(), 60u);
  for (int k = 0; k < 30; ++k) {
    EXPECT_EQ(same[size_t(k)], std::vector<int32_t>{k + 30});
    EXPECT_EQ(same[size_t(k + 30)], std::vector<int32_t>{k});
  }
}

// Hovering: 300 frames at one pose, one a second. Each frame is one place with every frame 10 s or
// more away from it (at least 280 of them), of which 64 are kept, spread from the first to the last.
// A slice (the one-flight validation cut) keeps its frames' times and poses and its flight; a
// track without poses stays without; a slice past the end is refused.
TEST(PlaceLossTest, ASliceOfATrackIsItsFrames) {
  PlaceTrack laps = TwoLaps();
  laps.flight = 3;
  const PlaceTrack tail = laps.Slice(45, 15);
  ASSERT_EQ(tail.timestamps.size(), 15u);
  ASSERT_EQ(tail.poses.size(), 15u);
  EXPECT_EQ(tail.flight, 3u);
  EXPECT_EQ(tail.frame(0).timestamp, 45.0);
  EXPECT_EQ(tail.frame(14).pose->x, 29.0);
  EXPECT_EQ(laps.Slice(0, 60).timestamps, laps.timestamps);
  EXPECT_TRUE(laps.Slice(60, 0).timestamps.empty());
  PlaceTrack still = laps;
  still.poses.clear();
  EXPECT_FALSE(still.Slice(10, 5).frame(4).pose.has_value());
  EXPECT_THROW(laps.Slice(50, 11), std::out_of_range);
  EXPECT_THROW(laps.Slice(61, 0), std::out_of_range);
}

TEST(PlaceLossTest, AHoverKeepsAtMostSixtyFourPlacesPerFrame) {
  PlaceTrack t;
  for (int i = 0; i < 300; ++i) t.timestamps.push_back(i), t.poses.push_back({1, 2, 0});
  const auto same = SamePlaceFrames(t, PlaceOptions{});
  for (const auto& frames : same) ASSERT_EQ(frames.size(), kMostSamePlaceFrames);
  EXPECT_EQ(same[0].front(), 10);
  EXPECT_EQ(same[150].front(), 0);
  EXPECT_LT(same[150].back(), 300);
  EXPECT_GT(same[150].back(), 280);
  EXPECT_TRUE(std::is_sorted(same[150].begin(), same[150].end()));
}

// Frames 0 and 1 are one place, 2 is apart from both, 3 has no odometry. Orthogonal unit
// descriptors are at cosine distance 1, equal ones at 0.
TEST(PlaceLossTest, TheLossIsTheMeanDistanceOfOnePlaceAndTheMeanHingeOfApart) {
  const std::vector<PlaceFrame> frames = {At(0, 0, 0, 0, 0), At(0, 20, 0.2, 0, 0), At(0, 5, 5, 0, 0),
                                          PlaceFrame{0, 30, std::nullopt}};
  const auto e = torch::eye(4);
  const PlaceOptions o;  // margin 0.5
  // One place equal, apart orthogonal: nothing to learn.
  const PlaceLoss none = WindowPlaceLoss(torch::stack({e[0], 2 * e[0], e[1], e[2]}), frames, o);
  EXPECT_EQ(none.same, 1);
  EXPECT_EQ(none.apart, 2);
  EXPECT_FLOAT_EQ(none.loss.item<float>(), 0.0f);
  // One place orthogonal (distance 1); frame 2 equal to frame 0 (hinge 0.5) and orthogonal to 1 (0).
  auto means = torch::stack({e[0], e[1], 3 * e[0], e[2]}).requires_grad_(true);
  const PlaceLoss both = WindowPlaceLoss(means, frames, o);
  EXPECT_FLOAT_EQ(both.loss.item<float>(), 1.0f + (0.5f + 0.0f) / 2);
  both.loss.backward();
  EXPECT_GT(means.grad()[1].abs().sum().item<float>(), 0.0f) << "frame 1 is pulled towards frame 0";
  EXPECT_EQ(means.grad()[3].abs().sum().item<float>(), 0.0f) << "frame 3 pairs with nothing";
}

// Every odd window of a batch ends where the window before it ends, a lap later or earlier, when
// such a window fits in the flight (frame k + 30 always; k - 30 when it leaves room for a window).
TEST(PlaceLossTest, TheSamplerPairsEachOddWindowWithTheOneBefore) {
  constexpr int kLength = 5;
  FlightFrames f;
  f.frames = FrameStore(torch::arange(60, torch::kFloat32).view({60, 1, 1, 1}).expand({60, 3, 2, 2}).contiguous());
  f.prev_actions = torch::zeros({60, 4});
  f.place = TwoLaps();
  const std::vector<FlightFrames> flights = {f};
  WindowSampler sampler(flights, kLength, 4, 9);
  sampler.PairPlaces(PlaceOptions{});
  int paired = 0;
  for (const int epoch : {0, 1, 2}) {
    sampler.StartEpoch(epoch);
    for (size_t b = 0; b < sampler.batches(); ++b) {
      const Batch batch = sampler.Get(b);
      for (size_t k = 0; k < batch.ends.size(); ++k) {  // the windows' contents are their ends'
        EXPECT_EQ(batch.frames[int64_t(k)][kLength - 1][0][0][0].item<float>(), float(batch.ends[k].timestamp));
      }
      for (size_t k = 1; k < batch.ends.size(); k += 2) {
        const int anchor = int(batch.ends[k - 1].timestamp), partner = int(batch.ends[k].timestamp);
        if (anchor < 30 || anchor - 30 >= kLength - 1) {
          EXPECT_EQ(std::abs(partner - anchor), 30) << "epoch " << epoch << " batch " << b;
          ++paired;
        }
      }
      const Batch second = sampler.Get(b, 1, 1);  // a shard of the odd window alone: the same partner
      EXPECT_TRUE(torch::equal(second.frames[0], batch.frames[1]));
    }
  }
  EXPECT_GT(paired, 0);
}

}  // namespace
}  // namespace lslam::train
