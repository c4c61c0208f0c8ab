// The three networks of the generative state-space model (shared/docs/REFERENCE.md):
//   prior       p(s_t | s_{t-1}, a_{t-1})         an LSTM cell and a linear head,
//   posterior   q(s_t | s_{t-1}, a_{t-1}, o_t)    a conv encoder of the frame, combined with the
//                                                  prior's hidden state, the previous state and
//                                                  the action,
//   likelihood  p(o_t | s_t)                      linear, then upsampling convolutions.
// Each outputs a diagonal Gaussian; std = softplus(x) + min_std.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "latentslam/train/train_config.h"

namespace lslam::train {

struct Gaussian {
  torch::Tensor mean, std;
};

// The prior's recurrent state (LSTM hidden and cell).
struct RecurrentState {
  torch::Tensor h, c;
};

struct PriorOptions {
  int latent_size, action_size, hidden;
  double min_std;
  static PriorOptions From(const ModelOptions& m);
};

class PriorImpl : public torch::nn::Module {
 public:
  explicit PriorImpl(const PriorOptions& o);
  // One step: the new recurrent state and p(s_t | ...).
  std::pair<RecurrentState, Gaussian> forward(const torch::Tensor& prev_state, const torch::Tensor& prev_action,
                                              const RecurrentState& rec);
  RecurrentState Initial(int64_t batch) const;

  PriorOptions options;
  torch::nn::LSTMCell cell{nullptr};
  torch::nn::Linear head{nullptr};
};
TORCH_MODULE(Prior);

struct PosteriorOptions {
  int image_size, latent_size, action_size, recurrent_size, hidden;
  std::vector<int> channels;
  double leaky_slope, min_std;
  static PosteriorOptions From(const ModelOptions& m);
  int feature_side() const { return image_size >> channels.size(); }
};

class PosteriorImpl : public torch::nn::Module {
 public:
  explicit PosteriorImpl(const PosteriorOptions& o);
  // frame: [B, 3, S, S] normalised; h: the prior's hidden state after this step's LSTM update.
  Gaussian forward(const torch::Tensor& frame, const torch::Tensor& prev_state, const torch::Tensor& prev_action,
                   const torch::Tensor& h);

  PosteriorOptions options;
  torch::nn::ModuleList convs;
  torch::nn::Linear features{nullptr}, head{nullptr};
};
TORCH_MODULE(Posterior);

struct LikelihoodOptions {
  int image_size, latent_size;
  int start_channels;         // channels at the smallest resolution (the encoder's last)
  std::vector<int> channels;  // one upsampling conv each, then a last one to RGB
  double leaky_slope;
  static LikelihoodOptions From(const ModelOptions& m);
};

class LikelihoodImpl : public torch::nn::Module {
 public:
  explicit LikelihoodImpl(const LikelihoodOptions& o);
  // The mean frame [B, 3, S, S] (normalised) for states [B, latent].
  torch::Tensor forward(const torch::Tensor& state);

  LikelihoodOptions options;
  torch::nn::Linear project{nullptr};
  torch::nn::ModuleList convs;
};
TORCH_MODULE(Likelihood);

// The three together, as trained and checkpointed.
class StateSpaceModelImpl : public torch::nn::Module {
 public:
  explicit StateSpaceModelImpl(const ModelOptions& m);
  ModelOptions options;
  Prior prior{nullptr};
  Posterior posterior{nullptr};
  Likelihood likelihood{nullptr};
};
TORCH_MODULE(StateSpaceModel);

// std = softplus(raw) + min_std
torch::Tensor PositiveStd(const torch::Tensor& raw, double min_std);

}  // namespace lslam::train
