// CI smoke training on real tiny synthetic flights, through the lslam-train app: the validation
// free energy falls, the export loads and runs, a stopped run resumes to the same result, and a
// diverging run stops with a clear message.
#include "latentslam/train/trainer.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>

#include "flight_fixtures.h"
#include "latentslam/infer/posterior_filter.h"
#include "latentslam/train/checkpoint.h"
#include "latentslam/train/sequence_data.h"
#include "small_model.h"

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
  for (const char* f :
       {"config.json", "metrics.jsonl", "checkpoints/checkpoint.pt", "model.pt", "loss.png", "reconstructions.png"}) {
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

// The compute formats train the same model: NCHW and channels-last to float rounding; bf16
// autocast close to it, and its export is a float32 model the onboard filter runs natively.
TEST_F(TrainerTest, TheComputeFormatsTrainTheSameModel) {
  std::map<std::string, double> validation;
  const bool bf16_runs = testing::Bf16ConvolutionRuns();  // small_model.h: not under an ISA limit
  for (const std::string v : {"channels_last fp32", "contiguous fp32", "channels_last bf16"}) {
    const std::string layout = v.substr(0, v.find(' ')), precision = v.substr(v.find(' ') + 1);
    if (precision == "bf16" && !bf16_runs) break;
    const fs::path run = dir_ / (layout + "-" + precision);
    const auto r = testing::RunCommand(Train("--out " + run.string() + " --set train.memory_format=" + layout +
                                             " --set train.precision=" + precision));
    ASSERT_EQ(r.status, 0) << r.output;
    validation[v] = LastValidation(Metrics(run));
    EXPECT_EQ(Json::parse(std::ifstream(run / "config.json"))["train"]["precision"], precision);
  }
  const double fp32 = validation["channels_last fp32"];
  EXPECT_NEAR(validation["contiguous fp32"], fp32, 1e-3 * fp32);
  if (!bf16_runs) GTEST_SKIP() << "fp32 formats checked; oneDNN limited below AVX-512 has no bf16 convolution here";
  EXPECT_NE(validation["channels_last bf16"], fp32);
  EXPECT_NEAR(validation["channels_last bf16"], fp32, 0.05 * fp32);
  auto m = torch::jit::load((dir_ / "channels_last-bf16" / "model.pt").string());
  for (const auto& p : m.parameters()) {
    EXPECT_EQ(p.scalar_type(), torch::kFloat);
    EXPECT_TRUE(p.is_contiguous());
  }
  EXPECT_EQ(infer::PosteriorFilter((dir_ / "channels_last-bf16" / "model.pt").string()).info().backend, "native");
  // A value it does not know is a config error naming the key.
  const auto r = testing::RunCommand(Train("--out " + (dir_ / "bad").string() + " --set train.precision=fp16"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("train.precision"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

// libgomp's idle threads spin 300,000 times by default, which halves training when another
// process shares the cores: lslam-train runs itself with GOMP_SPINCOUNT=10000 unless the user
// chose how OpenMP waits.
TEST_F(TrainerTest, TrainingRunsWithBoundedOpenMpSpinning) {
  const std::string check = App("train") + " --threads 1 --check --config " + LSLAM_SOURCE_DIR +
                            "/configs/train/tiny.json --data " + (dir_ / "a.h5").string();
  auto r = testing::RunCommand("env -u GOMP_SPINCOUNT -u OMP_WAIT_POLICY " + check);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("idle threads wait by GOMP_SPINCOUNT=10000"), std::string::npos) << r.output;
  r = testing::RunCommand("env -u GOMP_SPINCOUNT OMP_WAIT_POLICY=PASSIVE " + check);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("idle threads wait by OMP_WAIT_POLICY=PASSIVE\n"), std::string::npos) << r.output;
}

// More windows per batch than the flights hold (within the memory budget): a config error naming
// the key and the flights, and no run folder.
TEST_F(TrainerTest, ABatchTheFlightsCannotFillNamesTheKeyAndTheFlights) {
  const auto r = testing::RunCommand(Train("--out " + (dir_ / "big").string() + " --set train.batch_size=512"));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(
      r.output.substr(0, r.output.find_last_not_of('\n') + 1),
      {"train.batch_size: 512 windows of", "(train.sequence_length) do not fit", (dir_ / "a.h5").string()});
  EXPECT_FALSE(fs::exists(dir_ / "big"));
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

// ---- What a resume reads: the checkpoint, the run's config, its metrics, its folder ----

std::string FileBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::string Resume(const fs::path& run, const std::string& args = "") {
  return App("train") + " --threads 1 --log-level warn --resume " + run.string() + " " + args;
}

// The error line of a failed run (the output without its last newline).
std::string ErrorLine(const testing::CommandResult& r) {
  return r.output.substr(0, r.output.find_last_not_of('\n') + 1);
}

// A checkpoint with a few flipped bytes resumed and trained on silently to another result; now
// resuming and exporting refuse it (exit 3, naming the file), and nothing is written.
TEST_F(TrainerTest, ADamagedCheckpointIsRefusedNotTrainedOnOrExported) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=20")).status, 0);
  // Its model with one bit flipped in metadata.json (image_size 32 -> 22): not re-exported either.
  std::string model = FileBytes(run / "model.pt");
  const size_t size_at = model.rfind("\"image_size\": 32");
  ASSERT_NE(size_at, std::string::npos);
  model[size_at + 14] ^= 0x01;
  std::ofstream(dir_ / "flipped.pt", std::ios::binary) << model;
  auto e = testing::RunCommand(App("train") + " --log-level warn export --checkpoint " +
                               (dir_ / "flipped.pt").string() + " --out " + (dir_ / "m.pt").string());
  EXPECT_EQ(e.status, 3) << e.output;
  testing::ExpectOneLineWith(ErrorLine(e), {(dir_ / "flipped.pt").string() + ": the weights' checksum is",
                                            "metadata.json", "the file is damaged"});
  EXPECT_FALSE(fs::exists(dir_ / "m.pt"));
  fs::remove(run / "model.pt");
  const std::string good = FileBytes(CheckpointPath(run));
  std::string bad = good;
  for (const double at : {0.3, 0.5, 0.7}) bad[size_t(at * double(bad.size()))] ^= 0x04;
  std::ofstream(CheckpointPath(run), std::ios::binary) << bad;
  const std::string metrics = FileBytes(run / "metrics.jsonl"), config = FileBytes(run / "config.json");
  auto r = testing::RunCommand(Resume(run, "--set train.max_steps=0"));
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r),
                             {"lslam-train: error: " + CheckpointPath(run).string() + ": the checkpoint's checksum is",
                              "the file is damaged"});
  EXPECT_FALSE(fs::exists(run / "model.pt"));
  EXPECT_EQ(FileBytes(run / "metrics.jsonl"), metrics);
  EXPECT_EQ(FileBytes(run / "config.json"), config);
  r = testing::RunCommand(App("train") + " --log-level warn export --checkpoint " + run.string() + " --out " +
                          (dir_ / "m.pt").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {CheckpointPath(run).string() + ": the checkpoint's checksum is"});
  EXPECT_FALSE(fs::exists(dir_ / "m.pt")) << "damaged weights are not exported under a fresh checksum";
  // The intact checkpoint still resumes.
  std::ofstream(CheckpointPath(run), std::ios::binary) << good;
  r = testing::RunCommand(Resume(run, "--set train.max_steps=25"));
  EXPECT_EQ(r.status, 0) << r.output;
}

// Progress a checkpoint cannot have (here written with a valid checksum, so only the range and
// consistency checks stand between it and the sampler): exit 3 naming the file.
TEST_F(TrainerTest, ACheckpointsProgressIsChecked) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=20")).status, 0);
  const auto config = LoadTrainConfig((run / "config.json").string(), {});
  for (const auto& [progress, message] : std::vector<std::pair<Progress, std::string>>{
           {{20, 0, -5}, "progress: batch -5 is out of range"},
           {{int64_t(1) << 62, 0, 0}, "progress: step 4611686018427387904 is out of range"},
           {{0, int64_t(1) << 40, 0}, "progress: epoch 1099511627776 is out of range"},
           {{20, 0, 20}, "progress: step 20 (epoch 0, batch 20) does not fit this run's 3 batches per epoch"},
           {{21, 1, 2}, "progress: step 21 (epoch 1, batch 2) does not fit"}}) {
    StateSpaceModel model(config.model);
    torch::optim::Adam adam(model->parameters());
    SaveCheckpoint(CheckpointPath(run), model, adam, progress, config::ToJson(config).dump());
    const auto r = testing::RunCommand(Resume(run));
    EXPECT_EQ(r.status, 3) << r.output;
    testing::ExpectOneLineWith(ErrorLine(r), {CheckpointPath(run).string() + ": " + message});
  }
}

// A resume continues the run's own training: the keys that would change it are refused (exit 2,
// naming the key and where the new value came from) before any work; the schedule may change.
TEST_F(TrainerTest, AResumeMayChangeOnlyTheScheduleAndLogging) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=10")).status, 0);
  const std::string checkpoint = FileBytes(CheckpointPath(run)), config = FileBytes(run / "config.json");
  for (const auto& [set, key] : std::vector<std::pair<std::string, std::string>>{
           {"model.latent_size=8", "model.latent_size"},
           {"model.encoder_channels=[8,16,32,32]", "model.encoder_channels"},
           {"model.image_size=64", "model.image_size"},
           {"train.batch_size=4", "train.batch_size"},
           {"train.optimizer.lr=0.1", "train.optimizer.lr"},
           {"train.seed=5", "train.seed"}}) {
    const auto r = testing::RunCommand(Resume(run, "--set " + set));
    EXPECT_EQ(r.status, 2) << r.output;
    testing::ExpectOneLineWith(ErrorLine(r),
                               {"lslam-train: error: --set " + set + ": " + key + ": cannot change on --resume (" +
                                    (run / "config.json").string() + " has",
                                "a resume may change only train.epochs, train.max_steps"});
  }
  auto r = testing::RunCommand(Resume(run, "--data " + (dir_ / "a.h5").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"data.flights: cannot change on --resume"});
  EXPECT_EQ(FileBytes(CheckpointPath(run)), checkpoint);
  EXPECT_EQ(FileBytes(run / "config.json"), config);
  // A config.json edited by hand is held against the checkpoint's own config.
  auto edited = Json::parse(config);
  edited["train"]["batch_size"] = 4;
  std::ofstream(run / "config.json") << edited.dump(2);
  r = testing::RunCommand(Resume(run));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r),
                             {(run / "config.json").string() + ": train.batch_size: cannot change on --resume (" +
                              CheckpointPath(run).string() + " has 8, now 4)"});
  std::ofstream(run / "config.json") << config;
  r = testing::RunCommand(Resume(run,
                                 "--set train.max_steps=15 --set train.log_every=3 --set train.checkpoint_every=7 "
                                 "--set data.stream=true"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(Metrics(run).back()["step"], 15);
}

// kill -9 while a checkpoint or metrics.jsonl is being written leaves its temporary: --resume
// removes those of processes that no longer run (and keeps a live writer's).
TEST_F(TrainerTest, AResumeRemovesTheTemporariesOfAKilledRun) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=10")).status, 0);
  const fs::path stale = run / "checkpoints" / "checkpoint.pt.tmp-999999999-3",
                 stale_metrics = run / "metrics.jsonl.tmp-999999998-0",
                 live = run / ("config.json.tmp-" + std::to_string(::getpid()) + "-0");
  for (const auto& p : {stale, stale_metrics, live}) std::ofstream(p) << "partial";
  const auto r = testing::RunCommand(Resume(run, "--set train.max_steps=12"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_FALSE(fs::exists(stale_metrics));
  EXPECT_TRUE(fs::exists(live)) << "a running writer's temporary is its own";
}

// A damaged metrics.jsonl row is one line naming the file, the line and the problem (exit 3),
// not the JSON library's text; a last line cut short by a kill is dropped.
TEST_F(TrainerTest, ABadMetricsRowIsOneLineNamingTheFileAndLine) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=10")).status, 0);
  const std::string metrics = FileBytes(run / "metrics.jsonl");
  const std::string first = metrics.substr(0, metrics.find('\n') + 1), rest = metrics.substr(first.size());
  for (const auto& [row, problem] : std::vector<std::pair<std::string, std::string>>{
           {R"({"step": "x", "kl": 1})", "line 2: step: expected an integer, got \"x\""},
           {R"({"step": 5, "kl": "a"})", "line 2: kl: expected a number, got \"a\""},
           {R"({"step": -3})", "line 2: step: -3 is out of range"},
           {R"({"kl": 1})", "line 2: step: missing"},
           {R"([1, 2])", "line 2: not a JSON object"},
           {R"({"step": 5, "val_free_energy": nul)", "line 2: not JSON"}}) {
    std::ofstream(run / "metrics.jsonl", std::ios::binary) << first << row << "\n" << rest;
    const auto r = testing::RunCommand(Resume(run));
    EXPECT_EQ(r.status, 3) << r.output;
    testing::ExpectOneLineWith(ErrorLine(r),
                               {"lslam-train: error: " + (run / "metrics.jsonl").string() + ": " + problem});
  }
  std::ofstream(run / "metrics.jsonl", std::ios::binary) << metrics << R"({"step": 9, "kl)";
  const auto r = testing::RunCommand(Resume(run, "--set train.max_steps=12"));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(Metrics(run).back()["step"], 12);
}

// Sizes within each key's range that together take GBs are refused by an estimate of the whole
// (exit 2, naming the keys), as is a window longer than the flights can give; nothing is left.
TEST_F(TrainerTest, ATrainingOverItsMemoryBudgetOrWithoutWindowsIsRefusedBeforeAnyOutput) {
  const fs::path run = dir_ / "run";
  auto r = testing::RunCommand(Train("--out " + run.string() + " --set train.sequence_length=4096"));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"lslam-train: error: --set train.sequence_length=4096: train.batch_size, "
                                            "train.sequence_length, model.image_size: the training would need about",
                                            "above train.memory_budget_gib 4", "32768 frames per step"});
  EXPECT_FALSE(fs::exists(run));
  r = testing::RunCommand(
      Train("--out " + run.string() + " --set model.latent_size=4096 --set model.encoder_hidden=16384"));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"--set model.latent_size=4096: model.latent_size, model.encoder_hidden, "
                                            "model.prior_hidden, model.encoder_channels, model.decoder_channels: "
                                            "the training would need about"});
  EXPECT_FALSE(fs::exists(run));
  // --check refuses it as well, and a larger budget lets the estimate through.
  r = testing::RunCommand(Train("--check --set model.latent_size=4096 --set model.encoder_hidden=16384"));
  EXPECT_EQ(r.status, 2) << r.output;
  r =
      testing::RunCommand(Train("--check --set model.latent_size=4096 --set model.encoder_hidden=16384 "
                                "--set train.memory_budget_gib=64"));
  EXPECT_EQ(r.status, 0) << r.output;
  // Within the budget, but longer than the flights: one line, no run folder.
  r = testing::RunCommand(App("train") + " --threads 1 --log-level warn --config " + LSLAM_SOURCE_DIR +
                          "/configs/train/tiny.json --data " + (dir_ / "a.h5").string() + " --out " + run.string() +
                          " --set train.sequence_length=1000 --set train.batch_size=1");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"train.sequence_length: 1000 frames: the one flight", "too few"});
  EXPECT_FALSE(fs::exists(run));
  r = testing::RunCommand(
      Train("--out " + run.string() + " --set train.sequence_length=1000 --set train.batch_size=1"));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"train.sequence_length"});
  EXPECT_FALSE(fs::exists(run));
}

// Streamed, each flight keeps a file open: under a hard limit below the flights (and a margin of
// 64) the run is refused naming data.stream and the limit, before any output; a soft limit below
// them is raised to the hard one.
TEST_F(TrainerTest, AStreamedRunOverTheOpenFileLimitIsRefusedBeforeAnyOutput) {
  std::string data;
  for (int i = 0; i < 40; ++i) {
    const fs::path copy = dir_ / ("copy-" + std::to_string(i) + ".h5");
    fs::copy_file(dir_ / (i % 2 == 0 ? "a.h5" : "b.h5"), copy);
    data += " " + copy.string();
  }
  const auto command = [&](const fs::path& run) {
    return App("train") + " --threads 1 --log-level warn --config " + LSLAM_SOURCE_DIR + "/configs/train/tiny.json" +
           " --set data.stream=true --set train.max_steps=2 --out " + run.string() + " --data" + data;
  };
  const fs::path refused = dir_ / "refused", raised = dir_ / "raised";
  auto r = testing::RunCommand("ulimit -n 80 && " + command(refused));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"lslam-train: error: data.stream: 40 flights keep 40 files open, above "
                                            "the open-file limit 80 (ulimit -n"});
  EXPECT_FALSE(fs::exists(refused));
  r = testing::RunCommand("ulimit -n 80 && " + command(refused) + " --check");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {"data.stream: 40 flights keep 40 files open"});
  if (testing::RunCommand("test \"$(ulimit -Hn)\" = unlimited || test \"$(ulimit -Hn)\" -ge 200").status != 0) {
    GTEST_SKIP() << "the hard open-file limit is below 200: the raise is not checked";
  }
  r = testing::RunCommand("ulimit -Sn 50 && " + command(raised));
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(raised / "model.pt"));
}

// ---- Distributed training under the real torchrun (Debian's python3-torch) ----

// torchrun launching `ranks` processes on this machine, on a port of their own (CTest runs tests
// in parallel). Debian's torchrun needs --redirects/--tee 1 or 2 (PLATFORM-NOTES.md), which is
// what tools/lslam-torchrun adds.
std::string Torchrun(int ranks) {
  return std::string(LSLAM_SOURCE_DIR) + "/tools/lslam-torchrun --no_python --nproc_per_node=" + std::to_string(ranks) +
         " --master_port=" + std::to_string(testing::FreeTcpPort()) + " ";
}

#define LSLAM_SKIP_WITHOUT_TORCHRUN()                         \
  if (testing::RunCommand("command -v torchrun").status != 0) \
  GTEST_SKIP() << "torchrun not found (Debian's python3-torch ships it)"

std::map<std::string, torch::Tensor> Parameters(const fs::path& run) {
  const auto config = LoadTrainConfig(std::string(LSLAM_SOURCE_DIR) + "/configs/train/tiny.json", {});
  StateSpaceModel model(config.model);
  LoadCheckpoint(CheckpointPath(run), model, nullptr);
  std::map<std::string, torch::Tensor> out;
  for (const auto& p : model->named_parameters()) out[p.key()] = p.value().clone();
  return out;
}

// Flights streamed from their files (data.stream) train the same model as flights in memory:
// the batches are the same tensors (SequenceDataTest.StreamedFramesAreTheFramesInMemory), so
// every weight is equal after the same steps. One flight too, whose last frames validate.
TEST_F(TrainerTest, StreamedFlightsTrainTheModelOfFlightsInMemory) {
  const std::string two = (dir_ / "a.h5").string() + " " + (dir_ / "b.h5").string(), one = (dir_ / "a.h5").string();
  for (const std::string& data : {two, one}) {
    std::vector<fs::path> runs;
    for (const std::string stream : {"false", "true"}) {
      runs.push_back(dir_ / (std::to_string(data.size()) + "-" + stream));
      const auto r = testing::RunCommand(App("train") + " --threads 1 --log-level info --config " + LSLAM_SOURCE_DIR +
                                         "/configs/train/tiny.json --data " + data + " --out " + runs.back().string() +
                                         " --set train.max_steps=8 --set data.stream=" + stream);
      ASSERT_EQ(r.status, 0) << r.output;
      EXPECT_NE(r.output.find(stream == "true" ? "streamed from their files" : "held in memory"), std::string::npos)
          << r.output;
    }
    EXPECT_EQ(Json::parse(std::ifstream(runs[1] / "config.json"))["data"]["stream"], true);
    const auto a = Parameters(runs[0]), b = Parameters(runs[1]);
    ASSERT_EQ(a.size(), b.size());
    for (const auto& [name, value] : a) EXPECT_TRUE(torch::equal(value, b.at(name))) << name << " with " << data;
    EXPECT_EQ(LastValidation(Metrics(runs[0])), LastValidation(Metrics(runs[1]))) << data;
  }
}

// Two ranks with the global batch B on the tiny flights, against one process with batch B. The
// ranks draw the whole batch's reparameterisation noise and each uses its rows, so nothing needs
// disabling: the two runs are the same computation split differently.
TEST_F(TrainerTest, TwoRanksUnderTorchrunTrainAsOneProcessWithTheSameBatch) {
  LSLAM_SKIP_WITHOUT_TORCHRUN();
  const fs::path one = dir_ / "one", two = dir_ / "two";
  auto r = testing::RunCommand(Train("--out " + one.string() + " --set train.max_steps=5"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(Torchrun(2) + Train("--out " + two.string() + " --set train.max_steps=5"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto a = Parameters(one), b = Parameters(two);
  ASSERT_EQ(a.size(), b.size());
  double worst = 0;
  for (const auto& [name, value] : a) worst = std::max(worst, (value - b.at(name)).abs().max().item<double>());
  EXPECT_LE(worst, 1e-5) << "largest parameter difference after 5 steps";
  // Rank 0 alone wrote: one metrics row per event (two writers would double them), marked with
  // the world size and the communication per step.
  const auto rows_one = Metrics(one), rows_two = Metrics(two);
  ASSERT_EQ(rows_one.size(), rows_two.size());
  EXPECT_NEAR(LastValidation(rows_two), LastValidation(rows_one), 1e-6 * std::abs(LastValidation(rows_one)));
  for (const auto& row : rows_two) EXPECT_EQ(row["world_size"], 2) << row.dump();
  bool logged_traffic = false;
  for (const auto& row : rows_two) {
    if (row.contains("allreduce_bytes")) {
      logged_traffic = true;
      EXPECT_GT(row["allreduce_bytes"].get<double>(), 4.0 * double(a.size()));
      EXPECT_GE(row["comm_ms"].get<double>(), 0.0);
    }
  }
  EXPECT_TRUE(logged_traffic);
  EXPECT_TRUE(fs::exists(two / "model.pt"));
}

// A two-rank run killed (every process, kill -9) after a checkpoint resumes under torchrun to
// the uninterrupted run's final validation free energy; resumed by one process, it gets the
// same (the global batch and its noise do not depend on the world size).
TEST_F(TrainerTest, AKilledDistributedRunResumesToTheSameResult) {
  LSLAM_SKIP_WITHOUT_TORCHRUN();
  const fs::path full = dir_ / "full", killed = dir_ / "killed", moved = dir_ / "killed-one-rank";
  const std::string every = " --set train.checkpoint_every=5";
  auto r = testing::RunCommand(Torchrun(2) + Train("--out " + full.string() + every));
  ASSERT_EQ(r.status, 0) << r.output;
  // setsid: torchrun and its workers form one process group, killed together.
  r = testing::RunCommand("(setsid " + Torchrun(2) + Train("--out " + killed.string() + every) + " > " +
                          (dir_ / "killed.log").string() + " 2>&1 & pid=$!; for i in $(seq 1200); do [ -f " +
                          CheckpointPath(killed).string() +
                          " ] && break; sleep 0.05; done; kill -KILL -$pid; wait $pid)");
  ASSERT_TRUE(fs::exists(CheckpointPath(killed))) << r.output;
  ASSERT_FALSE(fs::exists(killed / "model.pt")) << "the run ended before it was killed";
  fs::copy(killed, moved, fs::copy_options::recursive);
  r = testing::RunCommand(Torchrun(2) + App("train") + " --threads 1 --log-level warn --resume " + killed.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const double expected = LastValidation(Metrics(full));
  EXPECT_EQ(Metrics(killed).back()["step"], 45);
  EXPECT_NEAR(LastValidation(Metrics(killed)), expected, 1e-6 * std::abs(expected));
  r = testing::RunCommand(App("train") + " --threads 1 --log-level warn --resume " + moved.string());
  ASSERT_EQ(r.status, 0) << r.output;
  // One process computes the batch of 8 where two ranks computed 4 + 4: only float rounding
  // may differ.
  EXPECT_NEAR(LastValidation(Metrics(moved)), expected, 1e-5 * std::abs(expected));
}

// A broken launch is a config error (exit 2) before any output, and it never waits for ranks.
TEST_F(TrainerTest, ABadWorldIsAConfigErrorBeforeAnyOutput) {
  const fs::path run = dir_ / "bad";
  const std::string world = "RANK=0 WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 ";
  auto r = testing::RunCommand("env -u MASTER_PORT " + world + Train("--out " + run.string()));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("lslam-train: error: MASTER_PORT: not set"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(run));
  r = testing::RunCommand(world + "MASTER_PORT=" + std::to_string(testing::FreeTcpPort()) + " " +
                          Train("--out " + run.string() + " --set train.batch_size=7"));
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("train.batch_size: 7 (the global batch) is not divisible by WORLD_SIZE 2"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(run));
}

// A rank that dies in the middle of training (launched by hand, so no torchrun tears the others
// down) makes the other fail with a clear message instead of waiting forever.
TEST_F(TrainerTest, ARankThatDiesStopsTheOthersWithAClearMessage) {
  const fs::path run = dir_ / "dies";
  const std::string world = "WORLD_SIZE=2 MASTER_ADDR=127.0.0.1 MASTER_PORT=" + std::to_string(testing::FreeTcpPort());
  const std::string train = Train("--out " + run.string() + " --set train.checkpoint_every=5 --dist-timeout 60");
  const auto t0 = std::chrono::steady_clock::now();
  const auto r =
      testing::RunCommand("(env RANK=1 " + world + " " + train + " > /dev/null 2>&1 & one=$!; env RANK=0 " + world +
                          " " + train + " & zero=$!; for i in $(seq 1200); do [ -f " + CheckpointPath(run).string() +
                          " ] && break; sleep 0.05; done; kill -KILL $one; wait $zero; echo \"rank 0 exit $?\")");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.output.find("rank 0 exit 1"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("lslam-train: error: rank 0/2: distributed training stopped while"), std::string::npos)
      << r.output;
  EXPECT_LT(seconds, 60.0) << "rank 0 noticed the dead rank only at the timeout, or never";
  EXPECT_FALSE(fs::exists(run / "model.pt"));
}

// The same metrics in TensorBoard's format, read back by an independent reader
// (tests/python/read_tfevents.py, with Debian's python3-protobuf); a resume starts a second
// file whose session START is past its checkpoint's step.
TEST_F(TrainerTest, TheMetricsAreInTensorBoardsFormatToo) {
  const std::string python = testing::PythonWithProtobuf();
  if (python.empty()) GTEST_SKIP() << "/usr/bin/python3 with google.protobuf not found (Debian's python3-protobuf)";
  const fs::path run = dir_ / "run";
  auto r = testing::RunCommand(Train("--out " + run.string() + " --set train.max_steps=20"));
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("train") + " --threads 1 --log-level warn --resume " + run.string() +
                          " --set train.max_steps=0");
  ASSERT_EQ(r.status, 0) << r.output;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(run)) {
    if (e.path().filename().string().rfind("events.out.tfevents.", 0) == 0) files.push_back(e.path());
  }
  ASSERT_EQ(files.size(), 2u) << "one event file per invocation";
  std::map<std::string, std::vector<std::pair<int64_t, double>>> scalars;
  std::vector<int64_t> starts, image_steps;
  for (const auto& f : files) {
    const auto read = testing::RunCommand(python + " " + std::string(LSLAM_SOURCE_DIR) +
                                          "/tests/python/read_tfevents.py " + f.string());
    ASSERT_EQ(read.status, 0) << read.output;
    std::istringstream lines(read.output);
    for (std::string line; std::getline(lines, line);) {
      const Json e = Json::parse(line);
      if (e.contains("session_log")) starts.push_back(e["step"]);
      for (const auto& [tag, v] : e["scalars"].items()) scalars[tag].emplace_back(e["step"], v.get<double>());
      for (const auto& [tag, v] : e["images"].items()) {
        EXPECT_EQ(tag, "reconstructions");
        image_steps.push_back(e["step"]);
        EXPECT_GT(v["width"].get<int>(), 0);
      }
    }
  }
  std::sort(starts.begin(), starts.end());
  EXPECT_EQ(starts, (std::vector<int64_t>{0, 21})) << "a new run's session at 0, the resumed one's past step 20";
  // Every metrics.jsonl value is there at its step (as float32), and nothing else is.
  std::map<std::string, std::vector<std::pair<int64_t, double>>> expected;
  for (const auto& row : Metrics(run)) {
    const bool epoch = row.contains("val_free_energy");
    for (const auto& [key, value] : row.items()) {
      if (!value.is_number() || key == "step" || key == "epoch" || key == "world_size") continue;
      const std::string tag =
          key.rfind("val_", 0) == 0 ? "validation/" + key.substr(4) : (epoch ? "epoch/" : "train/") + key;
      expected[tag].emplace_back(row["step"], double(float(value.get<double>())));
    }
  }
  for (auto* m : {&scalars, &expected}) {
    for (auto& [tag, points] : *m) std::stable_sort(points.begin(), points.end());
  }
  // Rows after the step-20 checkpoint were dropped from metrics.jsonl on resume; the first file
  // ended there too (max_steps 20), so the two agree point for point.
  EXPECT_EQ(scalars, expected);
  EXPECT_TRUE(scalars.count("validation/free_energy") && scalars.count("train/nll") && scalars.count("epoch/kl"));
  std::sort(image_steps.begin(), image_steps.end());
  EXPECT_EQ(image_steps, (std::vector<int64_t>{20, 45})) << "the reconstructions at each invocation's end";
}

// ---- Fine-tuning (train.init) and flights without commands ----

// With a learning rate of 0 the weights after a step are the ones the run started from, so the
// checkpoint shows what train.init set: from a run folder every network; from a model.pt the
// posterior and the prior's recurrent cell, while the prior's head and the likelihood keep their
// fresh initialisation.
TEST_F(TrainerTest, FineTuningStartsFromTheEarlierWeights) {
  const fs::path base = dir_ / "base", from_run = dir_ / "from-run", from_model = dir_ / "from-model";
  auto r = testing::RunCommand(Train("--out " + base.string()));
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string still = " --set train.optimizer.lr=0 --set train.max_steps=1";
  r = testing::RunCommand(Train("--out " + from_run.string() + " --init " + base.string() + still));
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(Train("--out " + from_model.string() + " --init " + (base / "model.pt").string() + still));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto trained = Parameters(base), run_init = Parameters(from_run), model_init = Parameters(from_model);
  int from_export = 0;
  for (const auto& [name, value] : trained) {
    EXPECT_TRUE(torch::equal(run_init.at(name), value)) << name;
    const bool exported = name.rfind("posterior.", 0) == 0 || name.rfind("prior.cell.", 0) == 0;
    from_export += exported;
    EXPECT_EQ(torch::equal(model_init.at(name), value), exported) << name;
  }
  EXPECT_EQ(from_export, 4 + 2 * 4 + 4) << "the LSTM cell, four convolutions, features and head";
  EXPECT_EQ(Json::parse(std::ifstream(from_run / "config.json"))["train"]["init"], base.string());
  // The fine-tuned run starts where the earlier one ended, not from scratch: its first
  // validation is below the untrained model's by what the earlier training gained.
  EXPECT_LT(Metrics(from_run).front()["val_free_energy"].get<double>(),
            Metrics(base).front()["val_free_energy"].get<double>() * 0.9);
}

TEST_F(TrainerTest, FineTuningAnotherModelIsRefusedNamingTheKey) {
  const fs::path base = dir_ / "base", run = dir_ / "run";
  ASSERT_EQ(testing::RunCommand(Train("--out " + base.string())).status, 0);
  for (const fs::path& source : {base, base / "model.pt"}) {
    const auto r = testing::RunCommand(
        Train("--out " + run.string() + " --init " + source.string() + " --set model.latent_size=8"));
    EXPECT_EQ(r.status, 2) << r.output;
    testing::ExpectOneLineWith(ErrorLine(r), {"train.init: ",
                                              "was trained with model.latent_size 16, this config "
                                              "has 8"});
    EXPECT_FALSE(fs::exists(run)) << source << ": nothing is written before the source is checked";
  }
  auto r = testing::RunCommand(Train("--out " + run.string() + " --set train.init=" + (dir_ / "nothing").string()));
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r),
                             {"train.init: " + (dir_ / "nothing").string(), "no such run folder or model"});
  r = testing::RunCommand(Train("--out " + run.string() + " --init " + (dir_ / "a.h5").string()));
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(ErrorLine(r), {(dir_ / "a.h5").string() + ": not a TorchScript model"});
}

// An imported public recording has no commands (one "none" column): it trains on zero commands
// beside flights that have them, and the model keeps the commanded flights' action names.
TEST_F(TrainerTest, AFlightWithoutCommandsTrainsOnZeroCommands) {
  auto sample = testing::MakeSampleFlight(60, 48, 64, /*groundtruth=*/false);
  sample.tracks.action_names = {kNoCommandsAction};
  sample.tracks.actions = RowMatrixXf::Zero(Eigen::Index(sample.size()), 1);
  const fs::path video = dir_ / "video.h5", run = dir_ / "run";
  testing::WriteSampleFlight(video, sample);
  const auto config = LoadTrainConfig(std::string(LSLAM_SOURCE_DIR) + "/configs/train/tiny.json", {});
  const FlightFrames frames = LoadFlightFrames(video.string(), config.model);
  EXPECT_EQ(frames.prev_actions.sizes(), (std::vector<int64_t>{60, 4}));
  EXPECT_EQ(frames.prev_actions.abs().sum().item<float>(), 0.0f);
  const auto r =
      testing::RunCommand(App("train") + " --threads 1 --log-level info --config " + LSLAM_SOURCE_DIR +
                          "/configs/train/tiny.json --set train.epochs=2 --data " + video.string() + " " +
                          (dir_ / "a.h5").string() + " " + (dir_ / "b.h5").string() + " --out " + run.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(video.string() + ": no commands; trained on zeros"), std::string::npos) << r.output;
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  torch::jit::load((run / "model.pt").string(), c10::nullopt, extra);
  EXPECT_EQ(Json::parse(extra["metadata.json"])["action_names"], Json(DefaultActionNames()));
}

// train.place.weight > 0: the place loss trains beside the free energy on the tiny flights' own
// odometry (pairs seen 5 s apart), logged per row as "place"; the run exports a model.
TEST_F(TrainerTest, ThePlaceLossTrainsBesideTheFreeEnergy) {
  const fs::path run = dir_ / "run";
  const auto r =
      testing::RunCommand(Train("--set train.epochs=2 --set train.place.weight=10 --set train.place.gap_s=5 "
                                "--out " +
                                run.string() + " 2>&1"));
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = Metrics(run);
  ASSERT_FALSE(rows.empty());
  double most = 0;
  for (const Json& row : rows) {
    if (row.contains("val_free_energy") && !row.contains("free_energy")) continue;  // validation before training
    ASSERT_TRUE(row.contains("place")) << row.dump();
    ASSERT_TRUE(std::isfinite(row["place"].get<double>())) << row.dump();
    EXPECT_GE(row["place"].get<double>(), 0) << row.dump();
    most = std::max(most, row["place"].get<double>());
  }
  EXPECT_GT(most, 0) << "the tiny flights have frames apart that start closer than the margin";
  EXPECT_TRUE(fs::exists(run / "model.pt"));
}

}  // namespace
}  // namespace lslam::train
