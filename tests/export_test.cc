#include "latentslam/train/export.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/train/checkpoint.h"
#include "latentslam/train/sequence_data.h"
#include "latentslam/util/errors.h"
#include "small_model.h"

namespace lslam::train {
namespace {
namespace fs = std::filesystem;

ModelOptions Small() { return lslam::testing::SmallModel(); }

struct Expected {
  torch::Tensor frames, actions, means;  // [T, 1, 3, S, S], [T, 1, A], [T, 1, latent]
};

// The training modules run as the filter the export describes: LSTM on (s, a), posterior, s = mean.
Expected RunTrainingModules(StateSpaceModel& model, int steps) {
  torch::NoGradGuard no_grad;
  const ModelOptions& m = model->options;
  Expected e{torch::randn({steps, 1, 3, m.image_size, m.image_size}), torch::randn({steps, 1, m.action_size}), {}};
  RecurrentState rec = model->prior->Initial(1);
  torch::Tensor s = torch::zeros({1, m.latent_size});
  std::vector<torch::Tensor> means;
  for (int t = 0; t < steps; ++t) {
    auto [next, prior] = model->prior->forward(s, e.actions[t], rec);
    s = model->posterior->forward(e.frames[t], s, e.actions[t], next.h).mean;
    means.push_back(s);
    rec = next;
  }
  e.means = torch::stack(means);
  return e;
}

void WriteRaw(const fs::path& p, const torch::Tensor& t) {
  const auto c = t.contiguous();
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(c.data_ptr<float>()), std::streamsize(c.numel() * 4));
}

class ExportTest : public ::testing::Test {
 protected:
  void SetUp() override {
    torch::manual_seed(5);
    dir_ = testing::TestDir("export");
    model_ = StateSpaceModel(Small());
    expected_ = RunTrainingModules(model_, 6);
    ModelMetadata meta;
    meta.config = {{"note", "test"}};
    meta.flights = {"a.h5"};
    ExportPosterior(model_, meta, dir_ / "model.pt");
  }
  fs::path dir_;
  StateSpaceModel model_{nullptr};
  Expected expected_;
};

TEST_F(ExportTest, TorchScriptGivesTheTrainingModulesMeans) {
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  torch::jit::Module m = torch::jit::load((dir_ / "model.pt").string(), c10::nullopt, extra);
  const auto meta = nlohmann::json::parse(extra["metadata.json"]);
  EXPECT_EQ(meta["latent_size"], 8);
  EXPECT_EQ(meta["image_size"], 32);
  EXPECT_EQ(meta["action_size"], 4);
  EXPECT_EQ(meta["flights"][0], "a.h5");
  EXPECT_EQ(meta["normalisation"]["std"], 0.25);
  auto state = m.get_method("initial_state")({});
  double worst = 0;
  for (int64_t t = 0; t < expected_.frames.size(0); ++t) {
    const auto out = m.get_method("step")({expected_.frames[t], expected_.actions[t], state}).toTuple();
    worst = std::max(worst, (out->elements()[0].toTensor() - expected_.means[t]).abs().max().item<double>());
    EXPECT_GT(out->elements()[1].toTensor().min().item<double>(), 0.0) << "std is positive";
    state = out->elements()[2];
  }
  EXPECT_LE(worst, 1e-5);
  // Its preprocessing is the trainer's.
  const auto rgb = torch::randint(0, 256, {48, 64, 3}, torch::kUInt8);
  const auto ours = PreprocessFrames(rgb.unsqueeze(0), Small());
  const auto theirs = m.get_method("preprocess")({rgb}).toTensor();
  EXPECT_LE((ours - theirs).abs().max().item<double>(), 1e-6);
}

TEST_F(ExportTest, PythonTorchJitLoadGivesTheSameMeans) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty() || testing::RunCommand(python + " -c 'import torch'").status != 0) {
    GTEST_SKIP() << "/usr/bin/python3 with torch not installed (tools/install-deps.sh)";
  }
  WriteRaw(dir_ / "frames.bin", expected_.frames);
  WriteRaw(dir_ / "actions.bin", expected_.actions);
  WriteRaw(dir_ / "means.bin", expected_.means);
  const auto r = testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/check_model.py " + dir_.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("model ok"), std::string::npos) << r.output;
}

// `lslam-train export`: a checkpoint's weights, with its config, progress and the action names of
// its first flight as the metadata.
TEST(ExportCheckpointTest, ExportsTheWeightsWithTheCheckpointsConfigAndTheFlightsActionNames) {
  const fs::path dir = testing::TestDir("export-checkpoint");
  auto sample = testing::MakeSampleFlight(4, 16, 16, false);
  sample.tracks.action_names = {"turn", "tilt", "bank", "lift"};
  testing::WriteSampleFlight(dir / "f.h5", sample);
  TrainConfig c;
  c.model = Small();
  c.train.epochs = 3;
  c.data.flights = {(dir / "f.h5").string()};
  torch::manual_seed(4);
  StateSpaceModel model(c.model);
  torch::optim::Adam adam(model->parameters());
  SaveCheckpoint(CheckpointPath(dir / "run"), model, adam, Progress{12, 1, 0}, config::ToJson(c).dump());
  ExportCheckpoint(dir / "run", dir / "model.pt");

  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  torch::jit::Module m = torch::jit::load((dir / "model.pt").string(), c10::nullopt, extra);
  const ModelMetadata meta = ParseModelMetadata(extra["metadata.json"], "model.pt");
  EXPECT_EQ(meta.step, 12);
  EXPECT_EQ(meta.action_names, (std::vector<std::string>{"turn", "tilt", "bank", "lift"}));
  EXPECT_EQ(meta.flights, c.data.flights);
  EXPECT_EQ(meta.config, config::ToJson(c));
  EXPECT_EQ(meta.image_size, 32);
  EXPECT_EQ(meta.latent_size, 8);
  EXPECT_EQ(meta.recurrent_size, 20);
  EXPECT_TRUE(torch::equal(m.attr("head_w").toTensor(), model->posterior->head->weight));
  EXPECT_TRUE(torch::equal(m.attr("lstm_w_ih").toTensor(), model->prior->cell->weight_ih));

  // The flight gone (exported elsewhere): the default names.
  fs::remove(dir / "f.h5");
  ExportCheckpoint(CheckpointPath(dir / "run"), dir / "model2.pt");
  torch::jit::load((dir / "model2.pt").string(), c10::nullopt, extra);
  EXPECT_EQ(ParseModelMetadata(extra["metadata.json"], "model2.pt").action_names, DefaultActionNames());

  std::ofstream(dir / "junk.pt") << "junk";
  try {
    ExportCheckpoint(dir / "junk.pt", dir / "model3.pt");
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "junk.pt").string() + ": not a usable checkpoint", 0), 0u) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "model3.pt"));
}

}  // namespace
}  // namespace lslam::train
