#include "latentslam/train/free_energy.h"

#include <cmath>

namespace lslam::train {

torch::Tensor GaussianKl(const Gaussian& q, const Gaussian& p) {
  const auto var_ratio = (q.std / p.std).pow(2);
  const auto mean_term = ((q.mean - p.mean) / p.std).pow(2);
  return 0.5 * (var_ratio + mean_term - 1.0 - var_ratio.log()).sum(-1);
}

torch::Tensor GaussianNll(const torch::Tensor& x, const torch::Tensor& mean, double std) {
  const double log_norm = std::log(std) + 0.5 * std::log(2.0 * M_PI);
  const auto per_element = (x - mean).pow(2) / (2.0 * std * std) + log_norm;
  return per_element.flatten(1).sum(1);
}

torch::Tensor SampleNoise(int64_t batch, int64_t steps, const ModelOptions& model) {
  return torch::randn({steps, batch, int64_t(model.latent_size)});
}

FreeEnergy SequenceFreeEnergy(StateSpaceModel& model, const torch::Tensor& frames, const torch::Tensor& prev_actions,
                              const torch::Tensor& noise, const SequenceOptions& o, torch::Tensor* reconstructions) {
  const int64_t batch = frames.size(0), steps = frames.size(1);
  RecurrentState rec = model->prior->Initial(batch);
  torch::Tensor state = torch::zeros({batch, model->options.latent_size});
  torch::Tensor kl = torch::zeros({batch}), nll = torch::zeros({batch});
  std::vector<torch::Tensor> recon;
  FreeEnergy f;
  for (int64_t t = 0; t < steps; ++t) {
    const torch::Tensor action = prev_actions.select(1, t);
    const torch::Tensor frame = frames.select(1, t);
    auto [next_rec, prior] = model->prior->forward(state, action, rec);
    const Gaussian post = model->posterior->forward(frame, state, action, next_rec.h);
    state = post.mean + post.std * noise[t];  // reparameterised sample
    if (t + 1 == steps) f.last_mean = post.mean;
    const torch::Tensor mean_frame = model->likelihood->forward(state);
    kl = kl + GaussianKl(post, prior);
    nll = nll + GaussianNll(frame, mean_frame, o.observation_std);
    if (reconstructions != nullptr) recon.push_back(mean_frame);
    rec = next_rec;
  }
  if (reconstructions != nullptr) *reconstructions = torch::stack(recon, 1);
  f.kl = kl.mean();
  f.nll = nll.mean();
  f.total = o.kl_weight * f.kl + f.nll;
  return f;
}

torch::Tensor OpenLoopPrediction(StateSpaceModel& model, const torch::Tensor& frames, const torch::Tensor& prev_actions,
                                 int observed) {
  const int64_t batch = frames.size(0), steps = frames.size(1);
  RecurrentState rec = model->prior->Initial(batch);
  torch::Tensor state = torch::zeros({batch, model->options.latent_size});
  std::vector<torch::Tensor> out;
  for (int64_t t = 0; t < steps; ++t) {
    const torch::Tensor action = prev_actions.select(1, t);
    auto [next_rec, prior] = model->prior->forward(state, action, rec);
    state = t < observed ? model->posterior->forward(frames.select(1, t), state, action, next_rec.h).mean : prior.mean;
    out.push_back(model->likelihood->forward(state));
    rec = next_rec;
  }
  return torch::stack(out, 1);
}

}  // namespace lslam::train
