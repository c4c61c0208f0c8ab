#include "latentslam/train/compute_format.h"

#include <gtest/gtest.h>

#include <ATen/autocast_mode.h>

#include "latentslam/train/free_energy.h"
#include "small_model.h"

namespace lslam::train {
namespace {

struct Step {
  double total = 0;
  std::vector<torch::Tensor> grads;
};

// One forward and backward pass of the small model on a fixed batch, with the given layout and
// precision; the model's parameters start from seed 0 every time.
Step RunStep(ConvLayout memory_format, ForwardPrecision precision) {
  torch::manual_seed(0);
  StateSpaceModel model(testing::SmallModel());
  ApplyMemoryFormat(model, memory_format);
  const auto frames = torch::randn({4, 5, 3, 32, 32});
  const auto actions = torch::randn({4, 5, 4});
  const auto noise = SampleNoise(4, 5, model->options);
  Step s;
  const FreeEnergy f = [&] {
    const PrecisionScope scope(precision);
    return SequenceFreeEnergy(model, frames, actions, noise, {0.5, 1.0});
  }();
  EXPECT_EQ(f.total.scalar_type(), torch::kFloat);
  f.total.backward();
  s.total = f.total.item<double>();
  for (const auto& p : model->parameters()) s.grads.push_back(p.grad().clone());
  return s;
}

double RelativeError(const Step& a, const Step& b) {
  double num = 0, den = 0;
  for (size_t i = 0; i < a.grads.size(); ++i) {
    num += (a.grads[i] - b.grads[i]).pow(2).sum().item<double>();
    den += b.grads[i].pow(2).sum().item<double>();
  }
  return std::sqrt(num / den);
}

TEST(ComputeFormatTest, ChannelsLastStoresTheConvolutionsNhwcAndKeepsTheParameters) {
  StateSpaceModel model(testing::SmallModel());
  std::vector<const void*> identity;
  for (const auto& p : model->parameters()) identity.push_back(p.unsafeGetTensorImpl());
  const auto before = model->posterior->parameters()[0].clone();
  ApplyMemoryFormat(model, ConvLayout::kChannelsLast);
  int convs = 0;
  const auto params = model->parameters();
  for (size_t i = 0; i < params.size(); ++i) {
    EXPECT_EQ(params[i].unsafeGetTensorImpl(), identity[i]) << "an optimiser built before would lose parameter " << i;
    if (params[i].dim() != 4) continue;
    ++convs;
    EXPECT_TRUE(params[i].is_contiguous(at::MemoryFormat::ChannelsLast));
    EXPECT_FALSE(params[i].is_contiguous());
  }
  EXPECT_EQ(convs, int(model->posterior->convs->size() + model->likelihood->convs->size()));
  EXPECT_TRUE(torch::equal(model->posterior->parameters()[0], before));
  ApplyMemoryFormat(model, ConvLayout::kContiguous);
  for (const auto& p : model->parameters()) EXPECT_TRUE(p.is_contiguous());
}

TEST(ComputeFormatTest, ChannelsLastComputesTheSameFreeEnergyAndGradients) {
  const Step nchw = RunStep(ConvLayout::kContiguous, ForwardPrecision::kFp32);
  const Step nhwc = RunStep(ConvLayout::kChannelsLast, ForwardPrecision::kFp32);
  EXPECT_NEAR(nhwc.total, nchw.total, 1e-5 * std::abs(nchw.total));
  EXPECT_LT(RelativeError(nhwc, nchw), 1e-4);
}

TEST(ComputeFormatTest, Bf16RunsTheLayersInBfloat16AndTheLossInFloat) {
  if (!testing::Bf16ConvolutionRuns()) GTEST_SKIP() << "oneDNN limited below AVX-512 has no bf16 convolution here";
  const auto x = torch::randn({2, 3, 8, 8});
  auto conv = torch::nn::Conv2d(torch::nn::Conv2dOptions(3, 4, 3));
  {
    const PrecisionScope scope(ForwardPrecision::kBf16);
    EXPECT_TRUE(at::autocast::is_cpu_enabled());
    EXPECT_EQ(conv->forward(x).scalar_type(), torch::kBFloat16);
  }
  EXPECT_FALSE(at::autocast::is_cpu_enabled());
  EXPECT_EQ(conv->forward(x).scalar_type(), torch::kFloat);
  {
    const PrecisionScope scope(ForwardPrecision::kFp32);
    EXPECT_EQ(conv->forward(x).scalar_type(), torch::kFloat);
  }
  // The whole step: the loss is float32 and close to the float32 step's; the gradients point the
  // same way (bfloat16 keeps 8 bits of mantissa: about 0.4 % per rounding).
  const Step fp32 = RunStep(ConvLayout::kChannelsLast, ForwardPrecision::kFp32);
  const Step bf16 = RunStep(ConvLayout::kChannelsLast, ForwardPrecision::kBf16);
  EXPECT_NE(bf16.total, fp32.total);
  EXPECT_NEAR(bf16.total, fp32.total, 1e-2 * std::abs(fp32.total));
  EXPECT_LT(RelativeError(bf16, fp32), 0.1);
}

}  // namespace
}  // namespace lslam::train
