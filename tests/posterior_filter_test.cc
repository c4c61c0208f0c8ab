#include "latentslam/infer/posterior_filter.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <fstream>
#include <iterator>

#include "flight_fixtures.h"
#include "latentslam/train/export.h"
#include "latentslam/train/sequence_data.h"
#include "latentslam/util/errors.h"
#include "small_model.h"

namespace lslam::infer {
namespace {
namespace fs = std::filesystem;

// The onboard filter (frozen, optimised for inference, own preprocessing) gives the exported
// module's own preprocess + step results, frame after frame, on real frames of a flight.
TEST(PosteriorFilterTest, MatchesTheExportedModuleStepByStep) {
  const std::string model = DefaultModelPath();
  ASSERT_TRUE(fs::exists(model)) << model;
  PosteriorFilter filter(model);
  auto reference = torch::jit::load(model);
  reference.eval();
  auto state = reference.get_method("initial_state")({});
  const auto sample = testing::MakeSampleFlight(6, 120, 160, false);
  double worst = 0;
  std::vector<float> prev(4, 0.0f);
  for (size_t n = 0; n < sample.size(); ++n) {
    const uint8_t* rgb = sample.rgb.data() + n * 120 * 160 * 3;
    const float* d = filter.Encode(FrameView{rgb, 160, 120, prev.data(), 4});
    torch::NoGradGuard no_grad;
    const auto frame =
        reference.get_method("preprocess")({torch::from_blob(const_cast<uint8_t*>(rgb), {120, 160, 3}, torch::kUInt8)});
    const auto action = torch::from_blob(prev.data(), {1, 4}).clone();
    const auto out = reference.get_method("step")({frame, action, state}).toTuple();
    state = out->elements()[2];
    const auto mean = out->elements()[0].toTensor();
    ASSERT_EQ(filter.size(), mean.size(1)) << "the module's own step says how long a descriptor is";
    for (int k = 0; k < filter.size(); ++k) worst = std::max(worst, std::abs(double(d[k]) - mean[0][k].item<double>()));
    for (int k = 0; k < 4; ++k) prev[size_t(k)] = sample.tracks.actions(long(n), k);
  }
  EXPECT_LE(worst, 1e-4);
  filter.Reset();
}

// Reset starts the filter again from the initial state: on either backend, a flight encoded
// after a Reset gives the descriptors and stds of its first pass, to the bit (the same code on the
// same inputs). The two backends' agreement is native_step_check_test's.
TEST(PosteriorFilterTest, ResetStartsTheFilterAgain) {
  const auto sample = testing::MakeSampleFlight(30, 120, 160, false);
  for (const PosteriorBackend backend : {PosteriorBackend::kNative, PosteriorBackend::kLibtorch}) {
    PosteriorFilter filter(DefaultModelPath(), backend);
    std::vector<std::vector<float>> passes[2];
    for (auto& pass : passes) {
      std::vector<float> prev(4, 0.0f);
      for (size_t n = 0; n < sample.size(); ++n) {
        const float* d = filter.Encode(FrameView{sample.rgb.data() + n * 120 * 160 * 3, 160, 120, prev.data(), 4});
        pass.emplace_back(d, d + filter.size());
        pass.back().insert(pass.back().end(), filter.uncertainty(), filter.uncertainty() + filter.size());
        for (int k = 0; k < filter.size(); ++k) EXPECT_GT(filter.uncertainty()[k], 0.0f);
        for (int k = 0; k < 4; ++k) prev[size_t(k)] = sample.tracks.actions(long(n), k);
      }
      filter.Reset();
    }
    EXPECT_EQ(passes[0], passes[1]) << filter.info().backend;
    EXPECT_NE(passes[0].front(), passes[0].back()) << "the state moves on from frame to frame";
  }
}

// When the archive's code is not what its weights and metadata describe (here: its leaky slope
// is 0.2, the metadata says 0.02), the native step would compute something else: the filter
// notices at load and runs libtorch, which runs the archive's own code.
TEST(PosteriorFilterTest, ANativeStepThatDisagreesFallsBackToLibtorch) {
  train::ModelOptions m = testing::SmallModel();
  m.leaky_slope = 0.2;
  torch::manual_seed(5);
  train::StateSpaceModel model(m);
  ModelMetadata meta;
  meta.action_names = DefaultActionNames();
  meta.config["model"] = {{"leaky_slope", 0.02}, {"min_std", m.min_std}};
  const fs::path dir = testing::TestDir("posterior-fallback");
  train::ExportPosterior(model, meta, dir / "model.pt");
  EXPECT_EQ(PosteriorFilter((dir / "model.pt").string()).info().backend, "libtorch");
  // The app says so on stderr, as its other log lines, never on stdout (where --check prints its
  // JSON), and not at all with --log-level off.
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(3, 32, 32, false));
  const std::string run = std::string(LSLAM_APP_DIR) + "/lslam-run --check --flight " + (dir / "f.h5").string() +
                          " --model " + (dir / "model.pt").string();
  for (const std::string level : {"warn", "off"}) {
    const auto r = testing::RunCommand("(" + run + " --log-level " + level + " > " + (dir / "out.json").string() +
                                       " 2> " + (dir / "err.txt").string() + ")");
    ASSERT_EQ(r.status, 0) << r.output;
    std::ifstream out(dir / "out.json"), err(dir / "err.txt");
    const std::string json((std::istreambuf_iterator<char>(out)), {}), log((std::istreambuf_iterator<char>(err)), {});
    EXPECT_TRUE(nlohmann::json::accept(json)) << level << ": stdout is not the resolved config alone:\n" << json;
    EXPECT_EQ(log.find("running it through libtorch") != std::string::npos, level == "warn") << level << ": " << log;
  }
  meta.config["model"]["leaky_slope"] = 0.2;  // the truth: the native step runs
  train::ExportPosterior(model, meta, dir / "model.pt");
  EXPECT_EQ(PosteriorFilter((dir / "model.pt").string()).info().backend, "native");
}

// The one preprocessing contract (lib/latentslam/io/model_metadata.h), written three times: the
// trainer's PreprocessFrames, the exported module's TorchScript `preprocess`, and the filter's
// in-place path. The same uint8 frames through all three agree, for a frame that is resized and
// one already at the model's size, with a normalisation other than the default.
TEST(PosteriorFilterTest, PreprocessingIsOneContract) {
  train::ModelOptions m = testing::SmallModel();
  m.pixel_mean = 0.4;
  m.pixel_std = 0.3;
  const fs::path path = testing::TestDir("posterior-preprocess") / "model.pt";
  torch::manual_seed(9);
  train::StateSpaceModel model(m);
  ModelMetadata meta;
  meta.action_names = DefaultActionNames();
  train::ExportPosterior(model, meta, path);
  PosteriorFilter filter(path.string());
  auto exported = torch::jit::load(path.string());
  for (const auto& [height, width] : {std::pair{48, 64}, std::pair{32, 32}, std::pair{120, 160}, std::pair{218, 291}}) {
    const auto rgb = torch::randint(0, 256, {height, width, 3}, torch::kUInt8);
    const auto trainer = train::PreprocessFrames(rgb.unsqueeze(0), m);
    const auto script = exported.get_method("preprocess")({rgb}).toTensor();
    const float* in_place = filter.Preprocess(FrameView{rgb.data_ptr<uint8_t>(), width, height, nullptr, 0});
    const auto onboard = torch::from_blob(const_cast<float*>(in_place), {1, 3, 32, 32}).clone();
    ASSERT_EQ(trainer.sizes(), script.sizes());
    ASSERT_EQ(trainer.sizes(), onboard.sizes());
    EXPECT_LE((trainer - script).abs().max().item<double>(), 1e-5) << height << "x" << width;
    EXPECT_LE((trainer - onboard).abs().max().item<double>(), 1e-5) << height << "x" << width;
    // Not trivially equal: the normalisation is applied (mean 0.4, std 0.3 map 0 to -4/3).
    EXPECT_NEAR(train::PreprocessFrames(torch::zeros({1, 4, 4, 3}, torch::kUInt8), m).min().item<double>(), -0.4 / 0.3,
                1e-6);
  }
}

// One flipped bit in the stored weights: libtorch loads the archive without a word, so the
// filter's checksum must refuse it; the intact copy loads.
TEST(PosteriorFilterTest, ADamagedWeightIsRefused) {
  const fs::path dir = testing::TestDir("posterior-damaged");
  torch::manual_seed(3);
  train::StateSpaceModel model(testing::SmallModel());
  ModelMetadata meta;
  meta.action_names = DefaultActionNames();
  train::ExportPosterior(model, meta, dir / "model.pt");
  EXPECT_NO_THROW(PosteriorFilter((dir / "model.pt").string()));
  // Where head_w's values sit in the (uncompressed) archive.
  const torch::Tensor w = torch::jit::load((dir / "model.pt").string()).attr("head_w").toTensor().contiguous();
  std::ifstream in(dir / "model.pt", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t at = bytes.find(std::string(static_cast<const char*>(w.data_ptr()), 64));
  ASSERT_NE(at, std::string::npos);
  bytes[at + 33] = char(bytes[at + 33] ^ 0x10);
  std::ofstream(dir / "damaged.pt", std::ios::binary) << bytes;
  const torch::Tensor damaged = torch::jit::load((dir / "damaged.pt").string()).attr("head_w").toTensor();
  ASSERT_FALSE(torch::equal(damaged, w)) << "the flip must land in the weights";
  const std::string m = testing::ErrorOf<DataError>([&] { PosteriorFilter((dir / "damaged.pt").string()); });
  testing::ExpectOneLineWith(m, {(dir / "damaged.pt").string(), "the weights' checksum is", "the file is damaged"});
}

TEST(PosteriorFilterTest, RejectsWhatIsNotAnExportedPosterior) {
  const fs::path dir = testing::TestDir("posterior-bad");
  std::ofstream(dir / "junk.pt") << "junk";
  try {
    PosteriorFilter f((dir / "junk.pt").string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()).rfind((dir / "junk.pt").string() + ": not a TorchScript model", 0), 0u) << e.what();
  }
  // A TorchScript module without the metadata or the filter methods.
  torch::jit::Module m("Other");
  m.define("def forward(self, x: Tensor) -> Tensor:\n    return x\n");
  m.save((dir / "other.pt").string());
  try {
    PosteriorFilter f((dir / "other.pt").string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("metadata.json: missing"), std::string::npos) << e.what();
  }
  // The shipped archive without its code/ records (a partial copy): TorchScript's own error type.
  if (const std::string python = testing::PythonWithH5py(); !python.empty()) {
    const auto r = testing::RunCommand(python +
                                       " -c \"import sys, zipfile; i = zipfile.ZipFile(sys.argv[1]); "
                                       "o = zipfile.ZipFile(sys.argv[2], 'w'); "
                                       "[o.writestr(n, i.read(n)) for n in i.namelist() if '/code/' not in n]\" " +
                                       DefaultModelPath() + " " + (dir / "nocode.pt").string());
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string message = testing::ErrorOf<DataError>([&] { PosteriorFilter f((dir / "nocode.pt").string()); });
    testing::ExpectOneLineWith(message,
                               {(dir / "nocode.pt").string() + ": not a TorchScript model (Unknown type name"});
  }
  PosteriorFilter ok(DefaultModelPath());
  EXPECT_THROW(ok.CheckActions({"yaw", "pitch", "roll"}, "flight x.h5"), DataError);
  EXPECT_NO_THROW(ok.CheckActions({"yaw", "pitch", "roll", "thrust"}, "flight x.h5"));
  try {
    ok.CheckActions({"pitch", "yaw", "roll", "thrust"}, "flight x.h5");
    FAIL() << "the same actions in another order are other actions";
  } catch (const DataError& e) {
    EXPECT_EQ(std::string(e.what()), "flight x.h5: gives the actions (pitch, yaw, roll, thrust) but the model " +
                                         DefaultModelPath() + " was trained on (yaw, pitch, roll, thrust)");
  }
}

}  // namespace
}  // namespace lslam::infer
