// CI smoke training on real tiny synthetic flights, through the lslam-train app: the validation
// free energy falls, the export loads and runs, a stopped run resumes to the same result, and a
// diverging run stops with a clear message.
#include "latentslam/train/trainer.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <fstream>

#include "flight_fixtures.h"

namespace lslam::train {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

std::vector<Json> Metrics(const fs::path& run) {
  std::vector<Json> rows;
  std::ifstream in(run / "metrics.jsonl");
  for (std::string line; std::getline(in, line);) rows.push_back(Json::parse(line));
  return rows;
}

double LastValidation(const std::vector<Json>& rows) {
  for (auto it = rows.rbegin(); it != rows.rend(); ++it) {
    if (it->contains("val_free_energy")) return (*it)["val_free_energy"];
  }
  return NAN;
}

// Each test gets its own folder and two tiny flights (CTest runs the tests in parallel).
class TrainerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::TestDir(std::string("trainer-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    for (const auto& [name, seed] : {std::pair{"a.h5", 11}, std::pair{"b.h5", 12}}) {
      const auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --seed " +
                                         std::to_string(seed) + " --out " + (dir_ / name).string());
      ASSERT_EQ(r.status, 0) << r.output;
    }
  }
  std::string Train(const std::string& args) const {
    return App("train") + " --threads 1 --log-level warn --config " + LSLAM_SOURCE_DIR +
           "/configs/train/tiny.json --data " + (dir_ / "a.h5").string() + " " + (dir_ / "b.h5").string() + " " + args;
  }
  fs::path dir_;
};

TEST_F(TrainerTest, SmokeRunLearnsAndExportsAWorkingModel) {
  const fs::path run = dir_ / "run";
  const auto r = testing::RunCommand(Train("--out " + run.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* f : {"config.json", "metrics.jsonl", "checkpoints/checkpoint.pt", "model.pt", "loss.png",
                        "reconstructions.png"}) {
    EXPECT_TRUE(fs::exists(run / f)) << f;
  }
  const auto rows = Metrics(run);
  ASSERT_FALSE(rows.empty());
  ASSERT_TRUE(rows.front().contains("val_free_energy")) << "the untrained model is validated first";
  const double before = rows.front()["val_free_energy"], after = LastValidation(rows);
  EXPECT_LT(after, 0.9 * before) << "validation free energy " << before << " -> " << after;
  int epochs = 0;
  for (const auto& row : rows) {
    for (const char* k : {"step", "epoch"}) EXPECT_TRUE(row.contains(k)) << row.dump();
    if (!row.contains("val_free_energy")) {
      for (const char* k : {"free_energy", "kl", "nll", "frames_per_s"}) EXPECT_TRUE(row.contains(k)) << row.dump();
    } else if (row["step"] != 0) {
      ++epochs;
      EXPECT_TRUE(row.contains("free_energy")) << row.dump();
    }
  }
  EXPECT_EQ(epochs, 15);
  // The export reloads and runs as a filter on a real frame.
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  auto m = torch::jit::load((run / "model.pt").string(), c10::nullopt, extra);
  const auto meta = Json::parse(extra["metadata.json"]);
  EXPECT_EQ(meta["flights"].size(), 2u);
  EXPECT_EQ(meta["config"]["train"]["epochs"], 15);
  const FlightReader flight(dir_ / "a.h5");
  auto rgb = torch::empty({flight.height(), flight.width(), 3}, torch::kUInt8);
  flight.ReadFrames(10, 1, rgb.data_ptr<uint8_t>());
  const auto frame = m.get_method("preprocess")({rgb}).toTensor();
  const auto out = m.get_method("step")({frame, torch::zeros({1, 4}), m.get_method("initial_state")({})}).toTuple();
  const auto mean = out->elements()[0].toTensor();
  EXPECT_EQ(mean.sizes(), (std::vector<int64_t>{1, 16}));
  EXPECT_TRUE(torch::isfinite(mean).all().item<bool>());
}

// Stopping after 20 steps and resuming gives the uninterrupted run's result: the checkpoint holds
// everything (weights, Adam state, progress, RNG) and the batches depend only on seed and epoch.
TEST_F(TrainerTest, ResumeContinuesWhereItStopped) {
  const fs::path full = dir_ / "full", split = dir_ / "split";
  ASSERT_EQ(testing::RunCommand(Train("--out " + full.string())).status, 0);
  auto r = testing::RunCommand(Train("--out " + split.string() + " --set train.max_steps=20"));
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(Metrics(split).back()["step"], 20);
  r = testing::RunCommand(App("train") + " --threads 1 --log-level warn --resume " + split.string() +
                          " --set train.max_steps=0");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto a = Metrics(full), b = Metrics(split);
  int64_t last = -1;
  for (const auto& row : b) {
    const int64_t step = row["step"];
    EXPECT_GE(step, last);
    last = step;
  }
  EXPECT_EQ(last, 45);
  EXPECT_NEAR(LastValidation(b), LastValidation(a), 1e-6 * std::abs(LastValidation(a)));
  // A run killed before its first checkpoint holds only its config.json: --resume trains it from
  // the start, to the same result.
  const fs::path early = dir_ / "early";
  fs::create_directories(early);
  fs::copy_file(full / "config.json", early / "config.json");
  r = testing::RunCommand(App("train") + " --threads 1 --log-level warn --resume " + early.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no checkpoint yet"), std::string::npos) << r.output;
  EXPECT_EQ(Metrics(early).back()["step"], 45);
  EXPECT_NEAR(LastValidation(Metrics(early)), LastValidation(a), 1e-6 * std::abs(LastValidation(a)));
  // And a finished run is not overwritten by a new one.
  r = testing::RunCommand(Train("--out " + full.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("already holds a training run"), std::string::npos) << r.output;
}

// More windows per batch than the flights hold: a config error naming the key and the flights.
TEST_F(TrainerTest, ABatchTheFlightsCannotFillNamesTheKeyAndTheFlights) {
  const auto r = testing::RunCommand(Train("--out " + (dir_ / "big").string() + " --set train.batch_size=4096"));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"train.batch_size: 4096 windows of", "(train.sequence_length) do not fit", (dir_ / "a.h5").string()});
}

TEST_F(TrainerTest, DivergenceStopsWithAClearMessage) {
  const fs::path run = dir_ / "diverge";
  const auto r = testing::RunCommand(Train("--out " + run.string() +
                                           " --set train.optimizer.lr=0.9 --set train.optimizer.grad_clip=0 "
                                           "--set train.observation_std=0.000001"));
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("non-finite free energy at step"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run / "model.pt"));
}

}  // namespace
}  // namespace lslam::train
