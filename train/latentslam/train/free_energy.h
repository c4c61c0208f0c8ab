// The free energy (negative ELBO) of the state-space model over sequences:
//   F = sum_t KL[q(s_t | s_{t-1}, a_{t-1}, o_t) || p(s_t | s_{t-1}, a_{t-1})] - log p(o_t | s_t)
// with one reparameterised posterior sample per step fed to the next step.
#pragma once

#include <torch/torch.h>

#include "latentslam/train/networks.h"

namespace lslam::train {

// KL[q || p] of diagonal Gaussians, summed over the last dimension: [B, D] -> [B].
torch::Tensor GaussianKl(const Gaussian& q, const Gaussian& p);

// -log N(x; mean, std^2) with a fixed scalar std, summed over all but the first dimension.
torch::Tensor GaussianNll(const torch::Tensor& x, const torch::Tensor& mean, double std);

struct FreeEnergy {
  torch::Tensor total;      // scalar: kl_weight * kl + nll, mean over the batch of sums over time
  torch::Tensor kl;         // scalar
  torch::Tensor nll;        // scalar
  torch::Tensor last_mean;  // [B, D]: the posterior mean at the last step (the place loss's)
};

struct SequenceOptions {
  double observation_std = 1.0;
  double kl_weight = 1.0;
};

// frames [B, L, 3, S, S] normalised; prev_actions [B, L, A] (a_{t-1} for step t, zeros before
// the first frame); noise [L, B, D] standard normal, the reparameterisation's (drawn by the
// caller, so that ranks splitting a batch use the single-process batch's noise: SampleNoise).
// With `reconstructions`, also returns the likelihood's means [B, L, 3, S, S].
FreeEnergy SequenceFreeEnergy(StateSpaceModel& model, const torch::Tensor& frames, const torch::Tensor& prev_actions,
                              const torch::Tensor& noise, const SequenceOptions& options,
                              torch::Tensor* reconstructions = nullptr);

// Standard normal noise [steps, batch, latent] from libtorch's default generator: the same
// numbers as one [batch, latent] draw per step when batch x latent is a multiple of 16 (libtorch
// fills normals in blocks of 16), as the trainer drew them before it ran distributed.
torch::Tensor SampleNoise(int64_t batch, int64_t steps, const ModelOptions& model);

// Filters the first `observed` frames with the posterior, then imagines the rest with the prior
// (open loop, state means), decoding every step: [B, L, 3, S, S].
torch::Tensor OpenLoopPrediction(StateSpaceModel& model, const torch::Tensor& frames, const torch::Tensor& prev_actions,
                                 int observed);

}  // namespace lslam::train
