#include "latentslam/train/checkpoint.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"
#include "small_model.h"

namespace lslam::train {
namespace {
namespace fs = std::filesystem;

ModelOptions Small() { return lslam::testing::SmallModel(); }

torch::optim::Adam MakeAdam(StateSpaceModel& model) {
  return torch::optim::Adam(model->parameters(), torch::optim::AdamOptions(1e-2));
}

// A deterministic optimiser step; loss: the sum of the weights, or of their squares.
void Step(StateSpaceModel& model, torch::optim::Adam& adam, bool squares = false) {
  adam.zero_grad();
  torch::Tensor loss = torch::zeros({});
  for (const auto& p : model->parameters()) loss = loss + (squares ? p.pow(2).sum() : p.sum());
  loss.backward();
  adam.step();
}

double MaxDifference(StateSpaceModel& a, StateSpaceModel& b) {
  torch::NoGradGuard no_grad;
  const auto pa = a->parameters(), pb = b->parameters();
  double worst = 0;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, (pa[i] - pb[i]).abs().max().item<double>());
  return worst;
}

std::string DataErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const DataError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(CheckpointTest, LoadRestoresWeightsAdamStateProgressAndRng) {
  const fs::path path = testing::TestDir("checkpoint") / "checkpoints" / "checkpoint.pt";
  torch::manual_seed(1);
  StateSpaceModel saved(Small());
  auto adam = MakeAdam(saved);
  for (int i = 0; i < 3; ++i) Step(saved, adam);
  SaveCheckpoint(path, saved, adam, Progress{7, 2, 3}, R"({"model": {"image_size": 32}})");
  const auto next_random = torch::rand({4});

  torch::manual_seed(2);  // other weights, a fresh optimiser, another RNG state
  StateSpaceModel loaded(Small());
  auto loaded_adam = MakeAdam(loaded);
  ASSERT_GT(MaxDifference(saved, loaded), 1e-3);
  std::string config;
  const Progress p = LoadCheckpoint(path, loaded, &loaded_adam, &config);
  EXPECT_EQ(p.step, 7);
  EXPECT_EQ(p.epoch, 2);
  EXPECT_EQ(p.batch, 3);
  EXPECT_EQ(config, R"({"model": {"image_size": 32}})");
  EXPECT_EQ(MaxDifference(saved, loaded), 0.0);
  EXPECT_TRUE(torch::equal(torch::rand({4}), next_random)) << "the RNG continues where it was saved";

  // Adam's moments and step count came back: the next step (on another loss) is the saved run's.
  // A fresh Adam's step follows only the new gradients, so this fails when the state is lost.
  Step(saved, adam, true);
  Step(loaded, loaded_adam, true);
  EXPECT_LE(MaxDifference(saved, loaded), 1e-7);
  StateSpaceModel fresh(Small());
  LoadCheckpoint(path, fresh, nullptr);
  auto fresh_adam = MakeAdam(fresh);
  Step(fresh, fresh_adam, true);
  EXPECT_GT(MaxDifference(saved, fresh), 1e-4) << "the test tells the restored state from a fresh one";
}

TEST(CheckpointTest, ReadCheckpointConfigReadsOnlyTheConfig) {
  const fs::path dir = testing::TestDir("checkpoint-config");
  StateSpaceModel model(Small());
  auto adam = MakeAdam(model);
  SaveCheckpoint(dir / "c.pt", model, adam, Progress{1, 0, 1}, R"({"train": {"epochs": 3}})");
  EXPECT_EQ(ReadCheckpointConfig(dir / "c.pt"), R"({"train": {"epochs": 3}})");
  EXPECT_EQ(CheckpointPath(dir / "run"), dir / "run" / "checkpoints" / "checkpoint.pt");
}

TEST(CheckpointTest, WhatIsNotACheckpointIsADataErrorNamingIt) {
  const fs::path dir = testing::TestDir("checkpoint-bad");
  const fs::path junk = dir / "junk.pt", missing = dir / "missing.pt";
  std::ofstream(junk) << "not a checkpoint";
  StateSpaceModel model(Small());
  for (const fs::path& p : {junk, missing}) {
    const std::string read = DataErrorOf([&] { ReadCheckpointConfig(p); });
    EXPECT_EQ(read.rfind(p.string() + ": ", 0), 0u) << read;
    const std::string load = DataErrorOf([&] { LoadCheckpoint(p, model, nullptr); });
    EXPECT_EQ(load.rfind(p.string() + ": ", 0), 0u) << load;
  }
  EXPECT_NE(DataErrorOf([&] { ReadCheckpointConfig(junk); }).find("not a usable checkpoint"), std::string::npos);
  EXPECT_NE(DataErrorOf([&] { ReadCheckpointConfig(missing); }).find("no checkpoint here"), std::string::npos);
  // A libtorch archive without the checkpoint's entries.
  torch::serialize::OutputArchive other;
  other.write("something", torch::ones({2}));
  other.save_to((dir / "other.pt").string());
  const std::string msg = DataErrorOf([&] { ReadCheckpointConfig(dir / "other.pt"); });
  EXPECT_EQ(msg.rfind((dir / "other.pt").string() + ": not a usable checkpoint", 0), 0u) << msg;
}

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// libtorch loads an archive with flipped bytes in its tensor data without complaint: the
// checkpoint's checksum turns every flip into an error naming the file, for loading and for
// reading its config, wherever in the file it lands.
TEST(CheckpointTest, AFlippedByteAnywhereIsRefused) {
  const fs::path dir = testing::TestDir("checkpoint-flipped");
  torch::manual_seed(1);
  StateSpaceModel model(Small());
  auto adam = MakeAdam(model);
  Step(model, adam);
  SaveCheckpoint(dir / "good.pt", model, adam, Progress{7, 2, 3}, R"({"train": {"epochs": 3}})");
  const std::string good = Bytes(dir / "good.pt");
  // One byte of the model's weights: found in the file as it is stored.
  const torch::Tensor w = model->posterior->head->weight.detach().contiguous();
  const size_t weights = good.find(std::string(static_cast<const char*>(w.data_ptr()), 64));
  ASSERT_NE(weights, std::string::npos);
  std::vector<size_t> at = {weights + 33};
  for (size_t i = 1; i < 40; ++i) at.push_back(i * good.size() / 40);  // and bytes all over the file
  int refused_by_checksum = 0;
  for (const size_t i : at) {
    std::string bad = good;
    bad[i] = char(bad[i] ^ 0x10);
    std::ofstream(dir / "bad.pt", std::ios::binary) << bad;
    StateSpaceModel loaded(Small());
    const std::string load = DataErrorOf([&] { LoadCheckpoint(dir / "bad.pt", loaded, nullptr); });
    EXPECT_EQ(load.rfind((dir / "bad.pt").string() + ": ", 0), 0u) << "byte " << i << ": " << load;
    EXPECT_EQ(load.find('\n'), std::string::npos) << load;
    EXPECT_EQ(DataErrorOf([&] { ReadCheckpointConfig(dir / "bad.pt"); }).rfind((dir / "bad.pt").string() + ": ", 0), 0u)
        << "byte " << i;
    if (load.find("the checkpoint's checksum is") != std::string::npos) ++refused_by_checksum;
  }
  const std::string weight = DataErrorOf([&] {
    std::string bad = good;
    bad[weights + 33] = char(bad[weights + 33] ^ 0x10);
    std::ofstream(dir / "bad.pt", std::ios::binary) << bad;
    LoadCheckpoint(dir / "bad.pt", model, nullptr);
  });
  testing::ExpectOneLineWith(weight,
                             {(dir / "bad.pt").string() + ": the checkpoint's checksum is", "the file is damaged"});
  EXPECT_GT(refused_by_checksum, 20) << "most of the file is the checksummed state";
  EXPECT_NO_THROW(LoadCheckpoint(dir / "good.pt", model, nullptr));
}

// The progress is range-checked on load (a checkpoint that says batch -5 crashed the trainer).
TEST(CheckpointTest, ProgressOutOfRangeIsRefused) {
  const fs::path dir = testing::TestDir("checkpoint-progress");
  StateSpaceModel model(Small());
  auto adam = MakeAdam(model);
  const int64_t big = int64_t(1) << 40;
  const std::vector<std::pair<Progress, std::string>> cases = {
      {{20, 0, -5}, "progress: batch -5 is out of range [0, 1000000000000]"},
      {{-1, 0, 0}, "progress: step -1 is out of range"},
      {{int64_t(1) << 62, 0, 0}, "progress: step 4611686018427387904 is out of range"},
      {{0, big, 0}, "progress: epoch 1099511627776 is out of range [0, 1000000]"},
      {{0, 0, big}, "progress: batch 1099511627776 is out of range"}};
  for (const auto& [progress, message] : cases) {
    SaveCheckpoint(dir / "c.pt", model, adam, progress, "{}");
    const std::string e = DataErrorOf([&] { LoadCheckpoint(dir / "c.pt", model, nullptr); });
    testing::ExpectOneLineWith(e, {(dir / "c.pt").string() + ": " + message});
  }
  SaveCheckpoint(dir / "c.pt", model, adam, Progress{1000000000000, 1000000, 0}, "{}");
  EXPECT_EQ(LoadCheckpoint(dir / "c.pt", model, nullptr).epoch, 1000000) << "the bounds themselves load";
}

// A libtorch archive with a checkpoint's entries but no checksum (as lslam-train wrote them
// before checksums) cannot be verified: refused.
TEST(CheckpointTest, ACheckpointWithoutChecksumIsRefused) {
  const fs::path dir = testing::TestDir("checkpoint-unchecked");
  StateSpaceModel model(Small());
  torch::serialize::OutputArchive archive, weights;
  model->save(weights);
  archive.write("model", weights);
  archive.write("progress", torch::tensor({int64_t(1), int64_t(0), int64_t(1)}));
  archive.write("config", c10::IValue(std::string("{}")));
  archive.save_to((dir / "old.pt").string());
  const std::string e = DataErrorOf([&] { LoadCheckpoint(dir / "old.pt", model, nullptr); });
  testing::ExpectOneLineWith(e, {(dir / "old.pt").string() + ": not a usable checkpoint (no checksum"});
}

}  // namespace
}  // namespace lslam::train
