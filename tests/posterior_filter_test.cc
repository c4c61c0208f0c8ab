#include "latentslam/infer/posterior_filter.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam::infer {
namespace {
namespace fs = std::filesystem;

// The onboard filter (frozen, optimised for inference, own preprocessing) gives the exported
// module's own preprocess + step results, frame after frame, on real frames of a flight.
TEST(PosteriorFilterTest, MatchesTheExportedModuleStepByStep) {
  const std::string model = DefaultModelPath();
  ASSERT_TRUE(fs::exists(model)) << model;
  PosteriorFilter filter(model);
  EXPECT_EQ(filter.size(), 32);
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
    const auto frame = reference.get_method("preprocess")({torch::from_blob(const_cast<uint8_t*>(rgb), {120, 160, 3}, torch::kUInt8)});
    const auto action = torch::from_blob(prev.data(), {1, 4}).clone();
    const auto out = reference.get_method("step")({frame, action, state}).toTuple();
    state = out->elements()[2];
    const auto mean = out->elements()[0].toTensor();
    for (int k = 0; k < 32; ++k) worst = std::max(worst, std::abs(double(d[k]) - mean[0][k].item<double>()));
    for (int k = 0; k < 4; ++k) prev[size_t(k)] = sample.tracks.actions(long(n), k);
  }
  EXPECT_LE(worst, 1e-4);
  filter.Reset();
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
  PosteriorFilter ok(DefaultModelPath());
  EXPECT_THROW(ok.CheckActions(3, "flight x.h5"), DataError);
  EXPECT_NO_THROW(ok.CheckActions(4, "flight x.h5"));
}

}  // namespace
}  // namespace lslam::infer
