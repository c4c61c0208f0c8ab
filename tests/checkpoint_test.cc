#include "latentslam/train/checkpoint.h"

#include <gtest/gtest.h>

#include <fstream>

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

}  // namespace
}  // namespace lslam::train
