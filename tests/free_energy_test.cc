#include "latentslam/train/free_energy.h"

#include <gtest/gtest.h>

#include <cmath>

#include "small_model.h"

namespace lslam::train {
namespace {

// KL[N(1, 0.5^2) || N(0, 1)] = log(1 / 0.5) + (0.5^2 + 1^2) / 2 - 1/2 per dimension.
TEST(FreeEnergyTest, KlMatchesClosedForm) {
  const Gaussian q{torch::ones({2, 3}), torch::full({2, 3}, 0.5)};
  const Gaussian p{torch::zeros({2, 3}), torch::ones({2, 3})};
  const double per_dim = std::log(2.0) + (0.25 + 1.0) / 2.0 - 0.5;
  const auto kl = GaussianKl(q, p);
  ASSERT_EQ(kl.sizes(), (std::vector<int64_t>{2}));
  EXPECT_NEAR(kl[0].item<double>(), 3 * per_dim, 1e-6);
  // Unequal prior std as well: KL[N(0, 2^2) || N(1, 1^2)] = log(1/2) + (4 + 1) / 2 - 1/2.
  const Gaussian q2{torch::zeros({1, 1}), torch::full({1, 1}, 2.0)};
  const Gaussian p2{torch::ones({1, 1}), torch::ones({1, 1})};
  EXPECT_NEAR(GaussianKl(q2, p2).item<double>(), std::log(0.5) + 2.5 - 0.5, 1e-6);
  EXPECT_NEAR(GaussianKl(q, q).abs().max().item<double>(), 0.0, 1e-7);
}

// -log N(x; mu, s^2) = (x - mu)^2 / (2 s^2) + log s + log(2 pi) / 2 per element.
TEST(FreeEnergyTest, NllMatchesClosedForm) {
  const auto x = torch::ones({2, 3, 4, 4});
  const auto mean = torch::zeros({2, 3, 4, 4});
  const double per_element = 1.0 / 8.0 + std::log(2.0) + 0.5 * std::log(2 * M_PI);
  const auto nll = GaussianNll(x, mean, 2.0);
  ASSERT_EQ(nll.sizes(), (std::vector<int64_t>{2}));
  EXPECT_NEAR(nll[1].item<double>(), 48 * per_element, 1e-4);
}

TEST(FreeEnergyTest, SequenceLossIsFiniteAndTrainsEveryNetwork) {
  ModelOptions m;
  m.image_size = 32;
  m.latent_size = 8;
  m.encoder_channels = {4, 8, 8, 8, 8};
  m.decoder_channels = {8, 8, 8, 4};
  m.encoder_hidden = 16;
  m.prior_hidden = 16;
  torch::manual_seed(0);
  StateSpaceModel model(m);
  const auto frames = torch::randn({3, 5, 3, 32, 32});
  const auto actions = torch::randn({3, 5, 4});
  torch::Tensor recon;
  const FreeEnergy f = SequenceFreeEnergy(model, frames, actions, SampleNoise(3, 5, m), {}, &recon);
  EXPECT_EQ(recon.sizes(), frames.sizes());
  EXPECT_TRUE(std::isfinite(f.total.item<double>()));
  EXPECT_GT(f.kl.item<double>(), 0.0);
  EXPECT_NEAR(f.total.item<double>(), f.kl.item<double>() + f.nll.item<double>(), 1e-3);
  f.total.backward();
  for (const auto& item : model->named_parameters()) {
    const torch::Tensor& grad = item.value().grad();
    ASSERT_TRUE(grad.defined()) << item.key();
    EXPECT_GT(grad.abs().sum().item<double>(), 0.0) << item.key() << " gets no gradient";
  }
  EXPECT_EQ(OpenLoopPrediction(model, frames, actions, 2).sizes(), frames.sizes());
}

// What data-parallel training rests on: two shards of a batch, each with its rows of the whole
// batch's noise, give the whole batch's free energy and gradients as their means.
TEST(FreeEnergyTest, ShardsOfABatchAverageToTheWholeBatch) {
  const ModelOptions m = testing::SmallModel();
  torch::manual_seed(3);
  StateSpaceModel model(m);
  const auto frames = torch::randn({4, 3, 3, 32, 32});
  const auto actions = torch::randn({4, 3, 4});
  const auto noise = SampleNoise(4, 3, m);
  const auto gradients = [&](int64_t begin, int64_t count, double* loss) {
    model->zero_grad();
    const FreeEnergy f = SequenceFreeEnergy(model, frames.narrow(0, begin, count), actions.narrow(0, begin, count),
                                            noise.narrow(1, begin, count), {});
    f.total.backward();
    *loss = f.total.item<double>();
    std::vector<torch::Tensor> g;
    for (const auto& p : model->parameters()) g.push_back(p.grad().clone());
    return g;
  };
  double whole = 0, first = 0, second = 0;
  const auto g = gradients(0, 4, &whole), g0 = gradients(0, 2, &first), g1 = gradients(2, 2, &second);
  EXPECT_NEAR((first + second) / 2, whole, 1e-5 * std::abs(whole));
  EXPECT_GT(std::abs(first - second), 1e-3) << "the shards differ, so the test can tell them apart";
  for (size_t i = 0; i < g.size(); ++i) {
    const double scale = g[i].abs().max().item<double>() + 1e-12;
    EXPECT_LT(((g0[i] + g1[i]) / 2 - g[i]).abs().max().item<double>(), 1e-5 * scale) << "parameter " << i;
  }
}

}  // namespace
}  // namespace lslam::train
