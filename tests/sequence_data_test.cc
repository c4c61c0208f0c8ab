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

// n frames [3, 32, 32], frame k filled with first + k.
torch::Tensor Tagged(int64_t n, float first) {
  return (torch::arange(n, torch::kFloat32) + first).view({n, 1, 1, 1}).expand({n, 3, 32, 32}).contiguous();
}

TEST(SequenceDataTest, FramesAreResizedNormalisedAndActionsShifted) {
  const fs::path path = testing::TestDir("seqdata-load") / "f.h5";
  const auto sample = testing::MakeSampleFlight(25, 48, 64, false);
  testing::WriteSampleFlight(path, sample);
  const FlightFrames f = LoadFlightFrames(path.string(), Small());
  EXPECT_FALSE(f.frames.streamed());
  const auto images = f.frames.Window(0, f.frames.size());
  EXPECT_EQ(images.sizes(), (std::vector<int64_t>{25, 3, 32, 32}));
  // Pixel (0, 0) of frame 3 is the mean of a 1.5 x 2 block, in [(0 - 0.5) / 0.25, (1 - 0.5) / 0.25].
  EXPECT_GE(images.min().item<float>(), -2.0f);
  EXPECT_LE(images.max().item<float>(), 2.0f);
  const auto raw = torch::from_blob(const_cast<uint8_t*>(sample.rgb.data()), {25, 48, 64, 3}, torch::kUInt8);
  EXPECT_TRUE(torch::allclose(images, PreprocessFrames(raw, Small())));
  EXPECT_EQ(f.prev_actions[0].abs().sum().item<float>(), 0.0f);
  EXPECT_FLOAT_EQ(f.prev_actions[7][0].item<float>(), sample.tracks.actions(6, 0));
  EXPECT_FLOAT_EQ(f.prev_actions[24][3].item<float>(), sample.tracks.actions(23, 3));
}

// Streamed (data.stream), a flight's frames are read per window, and every window, slice and
// batch is the same tensor as from memory, bit for bit: the same preprocessing of the same bytes.
TEST(SequenceDataTest, StreamedFramesAreTheFramesInMemory) {
  const fs::path dir = testing::TestDir("seqdata-stream");
  std::vector<FlightFrames> memory, streamed;
  for (int i = 0; i < 2; ++i) {
    const fs::path path = dir / ("f" + std::to_string(i) + ".h5");
    testing::WriteSampleFlight(path, testing::MakeSampleFlight(90 + size_t(i) * 17, 48, 64, false));
    memory.push_back(LoadFlightFrames(path.string(), Small(), size_t(i)));
    streamed.push_back(LoadFlightFrames(path.string(), Small(), size_t(i), true));
  }
  const FrameStore& m = memory[1].frames;
  const FrameStore& s = streamed[1].frames;
  ASSERT_TRUE(s.streamed());
  ASSERT_EQ(s.size(), 107);
  for (const auto& [first, count] : {std::pair{0, 107}, std::pair{63, 5}, std::pair{40, 66}, std::pair{106, 1}}) {
    EXPECT_TRUE(torch::equal(s.Window(first, count), m.Window(first, count))) << first << " + " << count;
  }
  const FrameStore tail = s.Slice(80, 27);  // the one-flight validation cut
  EXPECT_EQ(tail.size(), 27);
  EXPECT_TRUE(torch::equal(tail.Window(2, 20), m.Window(82, 20)));
  EXPECT_TRUE(torch::equal(tail.Slice(2, 20).Window(0, 20), m.Slice(80, 27).Slice(2, 20).Window(0, 20)));
  EXPECT_THROW(tail.Window(20, 8), std::out_of_range);
  EXPECT_THROW(s.Slice(100, 8), std::out_of_range);
  EXPECT_THROW(m.Window(-1, 2), std::out_of_range);
  WindowSampler a(memory, 6, 4, 5), b(streamed, 6, 4, 5);
  for (const int epoch : {0, 3}) {
    a.StartEpoch(epoch);
    b.StartEpoch(epoch);
    ASSERT_EQ(a.batches(), b.batches());
    for (size_t k = 0; k < a.batches(); ++k) {
      ASSERT_TRUE(torch::equal(a.Get(k).frames, b.Get(k).frames)) << "epoch " << epoch << " batch " << k;
      ASSERT_TRUE(torch::equal(a.Get(k, 1, 2).frames, b.Get(k, 1, 2).frames));
    }
  }
  const auto fixed_a = a.FixedBatches(7), fixed_b = b.FixedBatches(7);
  ASSERT_EQ(fixed_a.size(), fixed_b.size());
  for (size_t k = 0; k < fixed_a.size(); ++k) EXPECT_TRUE(torch::equal(fixed_a[k].frames, fixed_b[k].frames));
}

TEST(SequenceDataTest, WrongActionCountIsADataError) {
  const fs::path path = testing::TestDir("seqdata-actions") / "f.h5";
  testing::WriteSampleFlight(path, testing::MakeSampleFlight(5, 8, 8, false));
  ModelOptions m = Small();
  m.action_size = 3;
  EXPECT_THROW(LoadFlightFrames(path.string(), m), DataError);
  EXPECT_THROW(LoadFlightFrames(path.string(), m, 0, true), DataError);
}

TEST(SequenceDataTest, AnEpochCoversEachFrameOnceAndDependsOnlyOnSeedAndEpoch) {
  const fs::path dir = testing::TestDir("seqdata-windows");
  std::vector<FlightFrames> flights;
  for (int i = 0; i < 2; ++i) {
    testing::WriteSampleFlight(dir / ("f" + std::to_string(i) + ".h5"),
                               testing::MakeSampleFlight(53 + size_t(i) * 20, 8, 8, false));
    flights.push_back(LoadFlightFrames((dir / ("f" + std::to_string(i) + ".h5")).string(), Small()));
    // Tag every frame with its flight and index so windows can be recognised.
    flights.back().frames = FrameStore(Tagged(flights.back().frames.size(), float(i * 1000)));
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
  flights[0].frames = FrameStore(Tagged(50, 0));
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
