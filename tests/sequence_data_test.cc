#include "latentslam/train/sequence_data.h"

#include <gtest/gtest.h>

#include <set>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::train {
namespace {
namespace fs = std::filesystem;

ModelOptions Small() {
  ModelOptions m;
  m.image_size = 32;
  return m;
}

TEST(SequenceDataTest, FramesAreResizedNormalisedAndActionsShifted) {
  const fs::path path = testing::TestDir("seqdata-load") / "f.h5";
  const auto sample = testing::MakeSampleFlight(25, 48, 64, false);
  testing::WriteSampleFlight(path, sample);
  const FlightFrames f = LoadFlightFrames(path.string(), Small());
  EXPECT_EQ(f.images.sizes(), (std::vector<int64_t>{25, 3, 32, 32}));
  // Pixel (0, 0) of frame 3 is the mean of a 1.5 x 2 block, in [(0 - 0.5) / 0.25, (1 - 0.5) / 0.25].
  EXPECT_GE(f.images.min().item<float>(), -2.0f);
  EXPECT_LE(f.images.max().item<float>(), 2.0f);
  const auto raw = torch::from_blob(const_cast<uint8_t*>(sample.rgb.data()), {25, 48, 64, 3}, torch::kUInt8);
  EXPECT_TRUE(torch::allclose(f.images, PreprocessFrames(raw, Small())));
  EXPECT_EQ(f.prev_actions[0].abs().sum().item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(f.prev_actions[7][0].item<float>(), sample.tracks.actions(6, 0));
  EXPECT_FLOAT_EQ(f.prev_actions[24][3].item<float>(), sample.tracks.actions(23, 3));
}

TEST(SequenceDataTest, WrongActionCountIsADataError) {
  const fs::path path = testing::TestDir("seqdata-actions") / "f.h5";
  testing::WriteSampleFlight(path, testing::MakeSampleFlight(5, 8, 8, false));
  ModelOptions m = Small();
  m.action_size = 3;
  EXPECT_THROW(LoadFlightFrames(path.string(), m), DataError);
}

TEST(SequenceDataTest, AnEpochCoversEachFrameOnceAndDependsOnlyOnSeedAndEpoch) {
  const fs::path dir = testing::TestDir("seqdata-windows");
  std::vector<FlightFrames> flights;
  for (int i = 0; i < 2; ++i) {
    testing::WriteSampleFlight(dir / ("f" + std::to_string(i) + ".h5"),
                               testing::MakeSampleFlight(53 + size_t(i) * 20, 8, 8, false));
    flights.push_back(LoadFlightFrames((dir / ("f" + std::to_string(i) + ".h5")).string(), Small()));
    // Tag every frame with its flight and index so windows can be recognised.
    for (int64_t n = 0; n < flights.back().images.size(0); ++n) flights.back().images[n].fill_(float(i * 1000 + n));
  }
  WindowSampler a(flights, 5, 3, 42), b(flights, 5, 3, 42);
  for (const int epoch : {0, 1, 7}) {
    a.StartEpoch(epoch);
    b.StartEpoch(epoch);
    std::set<float> seen;
    for (size_t k = 0; k < a.batches(); ++k) {
      const Batch x = a.Get(k), y = b.Get(k);
      ASSERT_TRUE(torch::equal(x.frames, y.frames));
      ASSERT_EQ(x.frames.sizes(), (std::vector<int64_t>{3, 5, 3, 32, 32}));
      for (int64_t w = 0; w < 3; ++w) {
        const float first = x.frames[w][0][0][0][0].item<float>();
        for (int64_t t = 0; t < 5; ++t) {
          const float tag = x.frames[w][t][0][0][0].item<float>();
          EXPECT_EQ(tag, first + float(t)) << "a window is consecutive frames of one flight";
          EXPECT_TRUE(seen.insert(tag).second) << "frame " << tag << " twice in epoch " << epoch;
        }
      }
    }
    // 53 + 73 frames in windows of 5 after a random offset below 5: at least 9 + 13 windows,
    // so at least 7 full batches of 3.
    EXPECT_GE(a.batches(), 7u);
    EXPECT_EQ(seen.size(), a.batches() * 3 * 5);
  }
  a.StartEpoch(0);
  const Batch e0 = a.Get(0);
  a.StartEpoch(1);
  EXPECT_FALSE(torch::equal(e0.frames, a.Get(0).frames)) << "epochs are shuffled differently";
}

// 50 frames in windows of 5: 10 windows at offset 0, 9 at any other, so an epoch can have one
// batch of 5 fewer than the first; the trainer still asks for the first epoch's count. Such a
// batch is made of this epoch's windows (their offset), not of whatever lies past its plan.
TEST(SequenceDataTest, ABatchPastAShorterEpochTakesItsWindowsFromTheStart) {
  const fs::path dir = testing::TestDir("seqdata-short-epoch");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(50, 8, 8, false));
  std::vector<FlightFrames> flights = {LoadFlightFrames((dir / "f.h5").string(), Small())};
  for (int64_t n = 0; n < 50; ++n) flights[0].images[n].fill_(float(n));
  WindowSampler sampler(flights, 5, 5, 3);
  int full = -1, short_after_full = -1;
  for (int epoch = 0; epoch < 200 && short_after_full < 0; ++epoch) {
    sampler.StartEpoch(epoch);
    if (sampler.batches() == 2) full = epoch;
    if (sampler.batches() == 1 && full >= 0) short_after_full = epoch;
  }
  ASSERT_GE(short_after_full, 0) << "no epoch with 9 windows after one with 10";
  sampler.StartEpoch(full);
  sampler.StartEpoch(short_after_full);  // 9 windows, at an offset of 1-4
  const int offset = int(sampler.Get(0).frames[0][0][0][0][0].item<float>()) % 5;
  ASSERT_NE(offset, 0);
  const Batch past = sampler.Get(1);
  ASSERT_EQ(past.frames.sizes(), (std::vector<int64_t>{5, 5, 3, 32, 32}));
  for (int64_t w = 0; w < 5; ++w) {
    const float first = past.frames[w][0][0][0][0].item<float>();
    EXPECT_EQ(int(first) % 5, offset) << "window " << w << " is not one of this epoch's";
    for (int64_t t = 0; t < 5; ++t) EXPECT_EQ(past.frames[w][t][0][0][0].item<float>(), first + float(t));
  }
}

}  // namespace
}  // namespace lslam::train
