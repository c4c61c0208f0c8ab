#include "latentslam/train/networks.h"

namespace lslam::train {
namespace F = torch::nn::functional;

// The Gaussians are float32 also when the layers before them ran in bfloat16 (compute_format.h):
// a bfloat16 std cannot hold min_std beside 1, and the KL's log needs the bits.
torch::Tensor PositiveStd(const torch::Tensor& raw, double min_std) {
  return F::softplus(raw.to(torch::kFloat)) + min_std;
}

PriorOptions PriorOptions::From(const ModelOptions& m) {
  return {m.latent_size, m.action_size, m.prior_hidden, m.min_std};
}

PriorImpl::PriorImpl(const PriorOptions& o) : options(o) {
  cell = register_module("cell", torch::nn::LSTMCell(o.latent_size + o.action_size, o.hidden));
  head = register_module("head", torch::nn::Linear(o.hidden, 2 * o.latent_size));
}

RecurrentState PriorImpl::Initial(int64_t batch) const {
  return {torch::zeros({batch, options.hidden}), torch::zeros({batch, options.hidden})};
}

std::pair<RecurrentState, Gaussian> PriorImpl::forward(const torch::Tensor& prev_state,
                                                       const torch::Tensor& prev_action, const RecurrentState& rec) {
  auto [h, c] = cell->forward(torch::cat({prev_state, prev_action}, 1), std::make_tuple(rec.h, rec.c));
  const auto out = head->forward(h).chunk(2, 1);
  return {{h, c}, {out[0].to(torch::kFloat), PositiveStd(out[1], options.min_std)}};
}

PosteriorOptions PosteriorOptions::From(const ModelOptions& m) {
  return {m.image_size,     m.latent_size,      m.action_size, m.prior_hidden,
          m.encoder_hidden, m.encoder_channels, m.leaky_slope, m.min_std};
}

PosteriorImpl::PosteriorImpl(const PosteriorOptions& o) : options(o) {
  int in = 3;
  for (const int out : o.channels) {
    convs->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).stride(2).padding(1)));
    in = out;
  }
  register_module("convs", convs);
  const int side = o.feature_side();
  features = register_module("features", torch::nn::Linear(in * side * side, o.hidden));
  head = register_module(
      "head", torch::nn::Linear(o.hidden + o.recurrent_size + o.latent_size + o.action_size, 2 * o.latent_size));
}

Gaussian PosteriorImpl::forward(const torch::Tensor& frame, const torch::Tensor& prev_state,
                                const torch::Tensor& prev_action, const torch::Tensor& h) {
  torch::Tensor x = frame;
  const auto slope = F::LeakyReLUFuncOptions().negative_slope(options.leaky_slope);
  for (const auto& conv : *convs) x = F::leaky_relu(conv->as<torch::nn::Conv2d>()->forward(x), slope);
  x = F::leaky_relu(features->forward(x.flatten(1)), slope);
  const auto out = head->forward(torch::cat({x, h, prev_state, prev_action}, 1)).chunk(2, 1);
  return {out[0].to(torch::kFloat), PositiveStd(out[1], options.min_std)};
}

LikelihoodOptions LikelihoodOptions::From(const ModelOptions& m) {
  return {m.image_size, m.latent_size, m.encoder_channels.back(), m.decoder_channels, m.leaky_slope};
}

LikelihoodImpl::LikelihoodImpl(const LikelihoodOptions& o) : options(o) {
  const int side = o.image_size >> (o.channels.size() + 1);
  project = register_module("project", torch::nn::Linear(o.latent_size, o.start_channels * side * side));
  int in = o.start_channels;
  for (const int out : o.channels) {
    convs->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, out, 3).padding(1)));
    in = out;
  }
  convs->push_back(torch::nn::Conv2d(torch::nn::Conv2dOptions(in, 3, 3).padding(1)));
  register_module("convs", convs);
}

torch::Tensor LikelihoodImpl::forward(const torch::Tensor& state) {
  const int64_t side = options.image_size >> (options.channels.size() + 1);
  const auto slope = F::LeakyReLUFuncOptions().negative_slope(options.leaky_slope);
  torch::Tensor x = F::leaky_relu(project->forward(state), slope).view({-1, options.start_channels, side, side});
  const auto up = F::InterpolateFuncOptions().scale_factor(std::vector<double>{2.0, 2.0}).mode(torch::kNearest);
  for (size_t i = 0; i < convs->size(); ++i) {
    x = (*convs)[i]->as<torch::nn::Conv2d>()->forward(F::interpolate(x, up));
    if (i + 1 < convs->size()) x = F::leaky_relu(x, slope);
  }
  return x.to(torch::kFloat);  // normalised pixel space: no squashing
}

StateSpaceModelImpl::StateSpaceModelImpl(const ModelOptions& m) : options(m) {
  prior = register_module("prior", Prior(PriorOptions::From(m)));
  posterior = register_module("posterior", Posterior(PosteriorOptions::From(m)));
  likelihood = register_module("likelihood", Likelihood(LikelihoodOptions::From(m)));
}

}  // namespace lslam::train
