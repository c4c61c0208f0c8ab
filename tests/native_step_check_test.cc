#include "latentslam/infer/native_step_check.h"

#include <gtest/gtest.h>
#include <torch/script.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <memory>

#include "flight_fixtures.h"
#include "latentslam/infer/posterior_filter.h"
#include "latentslam/train/export.h"
#include "small_model.h"

namespace lslam::infer {
namespace {

// The shipped model, its step and the native backend built from its weights.
struct ShippedModel {
  torch::jit::Module module = torch::jit::load(DefaultModelPath());
  PosteriorFilter filter{DefaultModelPath(), PosteriorBackend::kLibtorch};
  torch::jit::Method step = module.get_method("step");
  c10::IValue initial = module.get_method("initial_state")({});
  PosteriorWeights weights() const {
    const ModelInfo& i = filter.info();
    return ReadPosteriorWeights(module, i.metadata.at("config").at("model"), i.image_size, i.latent_size,
                                i.action_size);
  }
};

// `n` frames of a rendered flight, preprocessed as the runtime does, with the commands before each.
std::pair<torch::Tensor, torch::Tensor> SampleSteps(PosteriorFilter& filter, size_t n) {
  const auto sample = testing::MakeSampleFlight(n, 120, 160, false);
  const int side = filter.info().image_size;
  torch::Tensor frames = torch::empty({long(n), 3, side, side}), actions = torch::zeros({long(n), 4});
  for (size_t k = 0; k < n; ++k) {
    const float* in = filter.Preprocess(FrameView{sample.rgb.data() + k * 120 * 160 * 3, 160, 120, nullptr, 0});
    std::memcpy(frames[long(k)].data_ptr<float>(), in, sizeof(float) * size_t(3 * side * side));
    if (k > 0) {
      for (int j = 0; j < 4; ++j) actions[long(k)][j] = sample.tracks.actions(long(k - 1), j);
    }
  }
  return {frames, actions};
}

// The shipped model's native step against libtorch's frozen step, 400 frames of a rendered
// flight, each step from libtorch's state: every output within the fp32 rounding bound of
// native_step_check.h, a bound from the arithmetic that holds on any CPU (also run in CI with
// oneDNN limited to AVX2: tools/test.sh). The same rule picks the backend at load.
TEST(NativeStepCheckTest, TheShippedModelsNativeStepIsWithinFp32Rounding) {
  ShippedModel m;
  const PosteriorWeights w = m.weights();
  NativePosterior native(w);
  const auto [frames, actions] = SampleSteps(m.filter, 400);
  const StepAgreement a = CompareSteps(m.step, m.initial, native, w, frames, actions);
  ::testing::Test::RecordProperty("worst_ratio", std::to_string(a.worst_ratio));
  ::testing::Test::RecordProperty("worst_difference", std::to_string(a.worst_difference));
  ::testing::Test::RecordProperty("worst_cosine_distance", std::to_string(a.worst_cosine_distance));
  EXPECT_EQ(a.steps, 400);
  EXPECT_TRUE(a.agrees()) << "the native step is " << a.worst_ratio << " times the fp32 rounding bound off";
  EXPECT_GT(a.largest, 0.1) << "descriptors this small would make the comparison empty";
  EXPECT_EQ(PosteriorFilter(DefaultModelPath()).info().backend, "native");
}

// The bf16 native step (the encoder's inputs, weights and activations in bf16) on the same 400
// frames: within bf16's rounding bound (the same rule with bf16's roundings added), and much
// farther from libtorch than the fp32 step is, so the test sees bf16 arithmetic, not fp32 run
// under another name. Skipped where oneDNN has no bf16 convolution for the CPU (it needs AVX-512).
TEST(NativeStepCheckTest, TheShippedModelsBf16StepIsWithinBf16RoundingAndNotFp32s) {
  ShippedModel m;
  const PosteriorWeights w = m.weights();
  std::unique_ptr<NativePosterior> bf16;
  try {
    bf16 = std::make_unique<NativePosterior>(w, NativePrecision::kBf16);
  } catch (const std::exception& e) {
    GTEST_SKIP() << "no bf16 kernels on this CPU: " << e.what();
  }
  const auto [frames, actions] = SampleSteps(m.filter, 400);
  const StepAgreement a = CompareSteps(m.step, m.initial, *bf16, w, frames, actions);
  ::testing::Test::RecordProperty("worst_ratio", std::to_string(a.worst_ratio));
  ::testing::Test::RecordProperty("worst_cosine_distance", std::to_string(a.worst_cosine_distance));
  EXPECT_EQ(a.steps, 400);
  EXPECT_TRUE(a.agrees()) << "the bf16 step is " << a.worst_ratio << " times the bf16 rounding bound off";
  // The same outputs judged as if the step were fp32: bf16's 2^-8 is 65,536 times fp32's 2^-24.
  NativePosterior fp32(w);
  const StepAgreement as_fp32 = CompareSteps(m.step, m.initial, fp32, w, frames, actions);
  EXPECT_GT(a.worst_difference, 100 * as_fp32.worst_difference) << "bf16 rounds far more than fp32";
  EXPECT_EQ(PosteriorFilter(DefaultModelPath(), PosteriorBackend::kNativeBf16).info().backend, "native_bf16");
}

// A native step that computes something else fails the same rule: a slope, a kernel flipped, two
// LSTM gates swapped, a layer 1 % off, a bias dropped, one weight of the head 0.001 off. Each must
// be caught on the first eight frames. The one weight is the first mean's, on the state input
// that holds the largest value over those frames (so its error, 0.001 times that value, does not
// depend on which model ships: a weight on an input near zero would change nothing).
TEST(NativeStepCheckTest, ANativeStepThatComputesSomethingElseFails) {
  ShippedModel m;
  const auto [frames, actions] = SampleSteps(m.filter, 8);
  const PosteriorWeights right = m.weights();
  const int R = right.recurrent_size;
  const int D = int(right.head_b.size()) / 2, A = int(actions.size(1));
  const int inputs = int(right.head_w.size()) / (2 * D), features = inputs - R - D - A;  // [features, h, s, a]
  int largest = 0;  // the state component of largest magnitude fed to the head over the frames
  {
    NativePosterior filter(right);
    float most = 0;
    for (int64_t k = 0; k + 1 < frames.size(0); ++k) {
      std::memcpy(filter.input(), frames[k].data_ptr<float>(), sizeof(float) * size_t(frames[k].numel()));
      const float* mean = filter.Step(k > 0 ? actions[k].data_ptr<float>() : nullptr);
      for (int j = 0; j < D; ++j) {
        if (std::abs(mean[j]) > most) most = std::abs(mean[j]), largest = j;
      }
    }
    ASSERT_GT(most, 1.0f) << "a state this small would hide a weight 0.001 off";
  }
  const std::vector<std::pair<std::string, std::function<void(PosteriorWeights&)>>> wrongs = {
      {"leaky slope 0.2 for 0.02", [](PosteriorWeights& w) { w.leaky_slope = 0.2; }},
      {"conv2's kernels flipped left to right",
       [](PosteriorWeights& w) {
         for (size_t k = 0; k < w.conv_w[2].size(); k += 3) std::swap(w.conv_w[2][k], w.conv_w[2][k + 2]);
       }},
      {"the LSTM's input and forget gates swapped",
       [R](PosteriorWeights& w) {
         const size_t in = w.lstm_w_ih.size() / size_t(4 * R), hh = size_t(R);
         std::swap_ranges(w.lstm_w_ih.begin(), w.lstm_w_ih.begin() + long(R * in), w.lstm_w_ih.begin() + long(R * in));
         std::swap_ranges(w.lstm_w_hh.begin(), w.lstm_w_hh.begin() + long(R * hh), w.lstm_w_hh.begin() + long(R * hh));
         std::swap_ranges(w.lstm_b_ih.begin(), w.lstm_b_ih.begin() + R, w.lstm_b_ih.begin() + R);
       }},
      {"the features layer 1 % too strong",
       [](PosteriorWeights& w) {
         for (float& v : w.features_w) v *= 1.01f;
       }},
      {"the head's bias dropped", [](PosteriorWeights& w) { std::fill(w.head_b.begin(), w.head_b.end(), 0.0f); }},
      {"one of the head's weights 0.001 off",
       [=](PosteriorWeights& w) { w.head_w[size_t(features + R + largest)] += 1e-3f; }},
  };
  for (const auto& [what, change] : wrongs) {
    PosteriorWeights w = right;
    change(w);
    NativePosterior native(w);
    const StepAgreement a = CompareSteps(m.step, m.initial, native, right, frames, actions);
    ::testing::Test::RecordProperty(what, std::to_string(a.worst_ratio));
    EXPECT_FALSE(a.agrees()) << what << ": " << a.worst_ratio << " of the bound";
  }
  NativePosterior native(right);
  EXPECT_TRUE(CompareSteps(m.step, m.initial, native, right, frames, actions).agrees());
}

// The bound is the arithmetic's, not the shipped model's: freshly initialised models of another
// shape (32x32 input, 8-d latent, four convolutions) on random frames and commands pass too.
TEST(NativeStepCheckTest, FreshModelsOfAnotherShapeAreWithinFp32Rounding) {
  for (const int seed : {1, 2, 3}) {
    torch::manual_seed(seed);
    const train::ModelOptions o = testing::SmallModel();
    train::StateSpaceModel model(o);
    ModelMetadata meta;
    meta.action_names = DefaultActionNames();
    meta.config["model"] = {{"leaky_slope", o.leaky_slope}, {"min_std", o.min_std}};
    const auto path = testing::TestDir("native-step-check-" + std::to_string(seed)) / "model.pt";
    train::ExportPosterior(model, meta, path);
    torch::jit::Module module = torch::jit::load(path.string());
    torch::jit::Method step = module.get_method("step");
    const PosteriorWeights w = ReadPosteriorWeights(module, meta.config["model"], o.image_size, o.latent_size, 4);
    NativePosterior native(w);
    const auto frames = 2 * torch::randn({50, 3, o.image_size, o.image_size});
    const auto actions = torch::randn({50, 4});
    const StepAgreement a = CompareSteps(step, module.get_method("initial_state")({}), native, w, frames, actions);
    ::testing::Test::RecordProperty("worst_ratio_seed_" + std::to_string(seed), std::to_string(a.worst_ratio));
    EXPECT_TRUE(a.agrees()) << "seed " << seed << ": " << a.worst_ratio << " of the bound";
    EXPECT_GT(a.largest, 0.01);
  }
}

}  // namespace
}  // namespace lslam::infer
