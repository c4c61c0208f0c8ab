// Whether the native step (native_posterior.h) computes what the archive's TorchScript step
// computes, judged by the arithmetic rather than by a tolerance tried on one CPU.
//
// Both steps are fp32 with sums in whatever order their kernels choose: oneDNN, OpenBLAS and
// ATen pick kernels per CPU (SSE4.1, AVX2, AVX-512), so the same model gives other last bits on
// other machines. The rule compares the two one step at a time, both from the same state (the
// recurrence would otherwise carry a rounding difference on from step to step, where nothing
// bounds it), and accepts the difference that fp32 rounding explains:
//
//   for every output k (mean and std) of every step, |native_k - libtorch_k| <= kSigmas sqrt(2) sd_k,
//
// where sd_k is the standard deviation of one fp32 evaluation's error in output k, propagated
// through the step in fp64 beside an exact evaluation of the same layers, with u = 2^-24 (fp32's
// unit roundoff). The model is probabilistic rounding error analysis (Higham and Mary, "A new
// approach to probabilistic rounding error analysis", SIAM J. Sci. Comput. 41(5), 2019): each
// rounding is an independent error of at most u, so a sum of n terms in any order is off by about
// sqrt(n) u sum|terms| (its worst case, n u sum|terms|, needs every rounding to fall the same way):
//  - y = W x + b: sd_y^2 = W^2 sd_x^2 + (sqrt(n + 1) u (|W| |x| + |b|))^2, n the fan-in
//    (C_in * 3 * 3 for a convolution; n + 2 for the LSTM's gates, whose two biases the native step
//    adds first); the incoming errors go through W^2, as independent errors do;
//  - leaky ReLU, sigmoid, tanh, softplus: the incoming sd times the function's slope at x, plus
//    kFunctionUlps ulp of the result for the function's own rounding;
//  - the LSTM cell's products and sum: sqrt(3) u (|sigmoid(f) c| + |sigmoid(i) tanh(g)|).
// The two steps' errors are independent, so their difference has sd sqrt(2) sd_k. The state
// both start from is exact (the same floats), so only this step's rounding counts.
//
// A bf16 native step (NativePrecision::kBf16) is judged by the same rule with its own sd: the
// frame, each weight of the convolutions and the features layer and each convolution's output are
// rounded to bf16 once (unit roundoff 2^-8), the sums stay fp32, so a layer adds the weights'
// independent errors 2^-8 sqrt(W^2 x^2) and its output's rounding 2^-8 |y|; the difference from
// libtorch's fp32 step has sd hypot(sd_bf16, sd_fp32).
//
// Measured (tests/native_step_check_test.cc, docs/robustness.md): on the shipped model over 400
// frames of a flight (25,600 outputs), the worst difference is 0.26-0.44 sd with oneDNN limited to
// SSE4.1, AVX or AVX2, OpenBLAS as Nehalem or Haswell and ATen's kernels at default or AVX2:
// kSigmas = 10 leaves a factor of 22 or more. A step that computes something else is thousands of
// sd off (a leaky slope of 0.2 for 0.02: 225,000; the LSTM's input and forget gates swapped:
// 2,400; one of the head's 27,904 weights off by 0.001: 300, 30 times the limit).
#pragma once

#include <torch/script.h>

#include <nlohmann/json.hpp>

#include "latentslam/infer/native_posterior.h"

namespace lslam::infer {

// Each elementary function's error, in fp32 ulps, taken for both implementations (glibc's
// expf/tanhf/log1pf are within 1-2 ulp, Sleef's u10 vector functions within 1.0 ulp).
inline constexpr double kFunctionUlps = 4.0;
// How many standard deviations of the difference the rule allows (a normal error beyond 10 sd
// has a probability below 1e-22).
inline constexpr double kSigmas = 10.0;

struct StepAgreement {
  int steps = 0;
  // The largest |native - libtorch| / (kSigmas sqrt(2) sd) over every output (mean and std) of
  // every step: at most 1 when the native step computes the archive's step.
  double worst_ratio = 0;
  double worst_difference = 0;       // the largest |native - libtorch| itself
  double worst_cosine_distance = 0;  // 1 - cos between the two means, the most of any step
  double largest = 0;                // the largest |mean|: a comparison of near-zeros says little
  bool agrees() const { return steps > 0 && worst_ratio <= 1.0; }
};

// The weights the native backend needs, from an exported archive's parameters (export.cc names
// them) and the model config in its metadata (`model`: leaky_slope, min_std). Throws
// std::exception when they are not all there.
PosteriorWeights ReadPosteriorWeights(const torch::jit::Module& module, const nlohmann::json& model_config,
                                      int image_size, int latent_size, int action_size);

// Steps `frames` ([T, 3, S, S], preprocessed) with `prev_actions` ([T, A]) through the archive's
// `step` and through `native` (built from `weights`), both from libtorch's state before each
// step, and applies the rule above. Leaves `native` reset.
StepAgreement CompareSteps(torch::jit::Method& step, const c10::IValue& initial_state, NativePosterior& native,
                           const PosteriorWeights& weights, const torch::Tensor& frames,
                           const torch::Tensor& prev_actions);

}  // namespace lslam::infer
