// The exported posterior's filter step without the TorchScript interpreter: the same layers
// (LSTM cell, five stride-2 convolutions, two linear layers) as oneDNN primitives created once,
// with the weights reordered once into the layouts oneDNN's kernels want and the leaky ReLUs
// fused into the layers before them. One step on a 64x64 frame is about 11 MFLOP; through
// TorchScript most of its time went into dispatching ~20 small ops (docs/BENCHMARKS.md).
// PosteriorFilter builds it from a model.pt's weights and checks it against libtorch's step
// before using it; libtorch stays the reference it is tested against.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace lslam::infer {

// The posterior's parameters as PyTorch stores them (row-major, [out, in(, kh, kw)]), and the
// two constants its TorchScript code holds.
struct PosteriorWeights {
  int image_size = 0, latent_size = 0, action_size = 0, recurrent_size = 0;
  double leaky_slope = 0.02, min_std = 1e-6;
  std::vector<float> lstm_w_ih, lstm_w_hh, lstm_b_ih, lstm_b_hh;  // [4R, D + A], [4R, R], [4R], [4R]
  std::vector<int> channels;                                      // each convolution's outputs
  std::vector<std::vector<float>> conv_w, conv_b;                 // [C_i, C_i-1, 3, 3], [C_i]
  int hidden = 0;                                                 // the features layer's outputs
  std::vector<float> features_w, features_b;                      // [hidden, C_last * side^2]
  std::vector<float> head_w, head_b;                              // [2D, hidden + R + D + A]
};

// The encoder's arithmetic (the five convolutions and the features layer, 95 % of the shipped
// model's multiply-adds per step): fp32, or bf16 inputs, weights and activations with fp32 sums (oneDNN's
// avx512_core_bf16 kernels, twice fp32's multiply-adds per instruction). The LSTM cell and the
// head stay fp32 either way.
enum class NativePrecision { kFp32, kBf16 };
inline const char* PrecisionName(NativePrecision p) { return p == NativePrecision::kBf16 ? "bf16" : "fp32"; }

class NativePosterior {
 public:
  // Throws std::invalid_argument when the shapes do not fit together, and dnnl::error when the
  // CPU has no kernel for `precision` (bf16 needs AVX-512).
  explicit NativePosterior(const PosteriorWeights& weights, NativePrecision precision = NativePrecision::kFp32);
  ~NativePosterior();
  NativePosterior(const NativePosterior&) = delete;
  NativePosterior& operator=(const NativePosterior&) = delete;

  // Where the next frame goes: 3 x S x S floats, channel-major, normalised.
  float* input();
  // One filter step on input() with the previous command (action_size floats; nullptr: zeros).
  // Returns the posterior mean (latent_size floats), valid until the next step; it is also the
  // state the next step starts from.
  const float* Step(const float* prev_action);
  const float* std() const;  // the posterior std of the last step
  void Reset();              // the initial state: zeros
  // The state the next step starts from: s (latent_size floats), the LSTM's h and c
  // (recurrent_size floats each), as the TorchScript step's state tuple holds them.
  void SetState(const float* s, const float* h, const float* c);
  std::string kernels() const;  // the oneDNN implementation of each layer, for logs
  NativePrecision precision() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace lslam::infer
