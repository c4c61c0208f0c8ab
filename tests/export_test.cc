#include "latentslam/train/export.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <fstream>
#include <iterator>

#include "flight_fixtures.h"
#include "latentslam/infer/posterior_filter.h"
#include "latentslam/infer/weights_checksum.h"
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
  std::ofstream(p, std::ios::binary)
      .write(reinterpret_cast<const char*>(c.data_ptr<float>()), std::streamsize(c.numel() * 4));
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
    meta.action_names = DefaultActionNames();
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

std::string Bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// `model`'s archive with `edit` applied to its metadata.json, stamped with the checksum of the
// edited metadata (a model that states what it is not, with a checksum that holds).
void SaveWithMetadata(const fs::path& model, const fs::path& out, const std::function<void(nlohmann::json&)>& edit) {
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  torch::jit::Module m = torch::jit::load(model.string(), c10::nullopt, extra);
  auto meta = nlohmann::json::parse(extra["metadata.json"]);
  edit(meta);
  if (meta.contains("weights_checksum") && meta["weights_checksum"] == "restamp") {
    meta["weights_checksum"] = infer::ModelChecksum(m, meta);
  }
  m.save(out.string(), {{"metadata.json", meta.dump(2)}});
}

// One flipped bit in metadata.json (image_size 32 -> 22, the normalisation's mean 0.5 -> 0.4 or
// std 0.25 -> 0.24, min_std 1e-06 -> 1e-07) used to run to another map: the model's checksum
// covers its metadata too, so each is refused on load with one line; the intact file loads.
TEST_F(ExportTest, AFlippedBitInTheMetadataIsRefused) {
  const std::string good = Bytes(dir_ / "model.pt");
  ASSERT_NO_THROW(infer::PosteriorFilter((dir_ / "model.pt").string()));
  for (const auto& [text, at] : std::vector<std::pair<std::string, size_t>>{
           {"\"image_size\": 32", 14}, {"\"mean\": 0.5", 10}, {"\"std\": 0.25", 10}, {"\"min_std\": 1e-06", 15}}) {
    const size_t where = good.rfind(text);  // image_size: the top-level one, after "config"
    ASSERT_NE(where, std::string::npos) << text;
    std::string bad = good;
    bad[where + at] = char(bad[where + at] ^ 0x01);  // 3 -> 2, 5 -> 4, 6 -> 7
    std::ofstream(dir_ / "flipped.pt", std::ios::binary) << bad;
    const std::string m = testing::ErrorOf<DataError>([&] { infer::PosteriorFilter((dir_ / "flipped.pt").string()); });
    testing::ExpectOneLineWith(
        m, {(dir_ / "flipped.pt").string() + ": the weights' checksum is", "metadata.json", "the file is damaged"});
    // ... and export does not bless it with a fresh checksum.
    const std::string e =
        testing::ErrorOf<DataError>([&] { ExportCheckpoint(dir_ / "flipped.pt", dir_ / "again.pt"); });
    testing::ExpectOneLineWith(e,
                               {(dir_ / "flipped.pt").string() + ": the weights' checksum is", "the file is damaged"});
    EXPECT_FALSE(fs::exists(dir_ / "again.pt"));
  }
}

// A model whose checksum holds but whose metadata states another input size than its code runs
// (image_size 96 or 1024 for a 32 x 32 model) is one line naming the file, not a TorchScript
// traceback.
TEST_F(ExportTest, AMetadataSizeTheModelDoesNotRunIsOneLine) {
  for (const int size : {96, 1024}) {
    SaveWithMetadata(dir_ / "model.pt", dir_ / "lying.pt", [&](nlohmann::json& m) {
      m["image_size"] = size;
      m["weights_checksum"] = "restamp";
    });
    const std::string m = testing::ErrorOf<DataError>([&] { infer::PosteriorFilter((dir_ / "lying.pt").string()); });
    testing::ExpectOneLineWith(m, {(dir_ / "lying.pt").string() + ": the model does not run on a " +
                                   std::to_string(size) + "x" + std::to_string(size) + " frame"});
  }
}

// Re-exporting a model.pt verifies its checksum first; one exported when the checksum covered
// the weights only (as the shipped model was) gets today's checksum, its weights unchanged.
TEST_F(ExportTest, ReExportingAnOlderModelVerifiesItsWeightsAndStampsTheMetadata) {
  SaveWithMetadata(dir_ / "model.pt", dir_ / "older.pt", [&](nlohmann::json& m) {
    m["weights_checksum"] = infer::WeightsOnlyChecksum(torch::jit::load((dir_ / "model.pt").string()));
  });
  // The filter refuses it, saying why and how to stamp it again (not "damaged").
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { infer::PosteriorFilter((dir_ / "older.pt").string()); }),
                             {"its checksum covers the weights only",
                              "lslam-train export --checkpoint " + (dir_ / "older.pt").string() + " --out NEW.pt"});
  ExportCheckpoint(dir_ / "older.pt", dir_ / "stamped.pt");
  EXPECT_NO_THROW(infer::PosteriorFilter((dir_ / "stamped.pt").string()));
  auto a = torch::jit::load((dir_ / "model.pt").string()), b = torch::jit::load((dir_ / "stamped.pt").string());
  for (const auto& p : a.named_parameters()) EXPECT_TRUE(torch::equal(p.value, b.attr(p.name).toTensor())) << p.name;
  // A weights-only checksum that does not hold is damage, refused like any other.
  SaveWithMetadata(dir_ / "model.pt", dir_ / "older-bad.pt",
                   [&](nlohmann::json& m) { m["weights_checksum"] = "0123456789abcdef"; });
  EXPECT_THROW(ExportCheckpoint(dir_ / "older-bad.pt", dir_ / "x.pt"), DataError);
  EXPECT_FALSE(fs::exists(dir_ / "x.pt"));
}

}  // namespace
}  // namespace lslam::train
