#include "latentslam/infer/native_step_check.h"

#include <cstring>
#include <limits>
#include <string>

namespace lslam::infer {
namespace {

constexpr double kU = 1.0 / double(1 << 24);     // fp32's unit roundoff, 2^-24
constexpr double kBf16U = 1.0 / double(1 << 8);  // bf16's (8 significant bits), 2^-8

// Where a step's encoder rounds beyond fp32's sums (native_posterior.h's NativePrecision): in
// bf16 the frame, every weight and every convolution's output are rounded to bf16 once.
struct Rounding {
  double input = 0;     // the frame
  double weights = 0;   // each convolution's and the features layer's weights
  double outputs = kU;  // each convolution's output, after its leaky ReLU
};

Rounding RoundingOf(NativePrecision p) {
  if (p == NativePrecision::kBf16) return {kBf16U, kBf16U, kBf16U};
  return {};
}

// A floor under every error's sd: fp32 results below the normal range (2^-126) lose absolute
// precision instead, at most 2^-149 per operation; 1e-30 covers any sum here many times over.
constexpr double kUnderflow = 1e-30;

std::vector<float> Values(const torch::jit::Module& m, const std::string& name) {
  const torch::Tensor t = m.attr(name).toTensor().to(torch::kFloat).contiguous();
  return {t.data_ptr<float>(), t.data_ptr<float>() + t.numel()};
}

// The fp32 weights as fp64 tensors (exactly: every float is a double).
torch::Tensor Exact(const std::vector<float>& v, std::vector<int64_t> shape) {
  return torch::from_blob(const_cast<float*>(v.data()), shape, torch::kFloat).to(torch::kDouble);
}

// A value computed exactly (in fp64, from the same fp32 weights and inputs) and the standard
// deviation of one fp32 evaluation's error in it, under the model of the header.
struct Bounded {
  torch::Tensor value, sd;
};

torch::Tensor Hypot(const torch::Tensor& a, const torch::Tensor& b) { return (a * a + b * b).sqrt(); }

// y = W x + b: the inputs' errors carried through W (independent: variances through W^2), the
// sum's own rounding, sqrt(n + 1) u (|W| |x| + |b|), and with weights rounded by `weights_u`
// each product's independent error, weights_u sqrt(W^2 x^2).
Bounded Affine(const Bounded& x, const torch::Tensor& w, const torch::Tensor& b, double weights_u) {
  const double local = std::sqrt(double(w.size(1) + 1)) * kU;
  const torch::Tensor carried = torch::linear(x.sd.square(), w.square()).sqrt();
  const torch::Tensor rounded = weights_u * torch::linear(x.value.square(), w.square()).sqrt();
  return {torch::linear(x.value, w, b),
          Hypot(Hypot(carried, rounded), local * torch::linear(x.value.abs(), w.abs(), b.abs()))};
}

Bounded Convolution(const Bounded& x, const torch::Tensor& w, const torch::Tensor& b, double weights_u) {
  const double local = std::sqrt(double(w.size(1) * w.size(2) * w.size(3) + 1)) * kU;
  const auto conv = [](const torch::Tensor& in, const torch::Tensor& k, const torch::Tensor& bias) {
    return torch::conv2d(in, k, bias, /*stride=*/2, /*padding=*/1);
  };
  const torch::Tensor carried = conv(x.sd.square(), w.square(), {}).sqrt();
  const torch::Tensor rounded = weights_u * conv(x.value.square(), w.square(), {}).sqrt();
  return {conv(x.value, w, b), Hypot(Hypot(carried, rounded), local * conv(x.value.abs(), w.abs(), b.abs()))};
}

// Its slope on the incoming error, and the result rounded once by `output_u`.
Bounded LeakyRelu(const Bounded& z, double slope, double output_u = kU) {
  const torch::Tensor a = torch::leaky_relu(z.value, slope);
  return {a, Hypot(torch::where(z.value > 0, z.sd, slope * z.sd), output_u * a)};
}

// An elementary function with derivative `slope` at x, within kFunctionUlps of its value `f`.
Bounded Function(const Bounded& x, const torch::Tensor& f, const torch::Tensor& slope) {
  return {f, Hypot(slope * x.sd, kFunctionUlps * kU * f)};
}

Bounded Sigmoid(const Bounded& x) {
  const torch::Tensor f = torch::sigmoid(x.value);
  return Function(x, f, f * (1 - f));
}

Bounded Tanh(const Bounded& x) {
  const torch::Tensor f = torch::tanh(x.value);
  return Function(x, f, 1 - f * f);
}

Bounded Slice(const Bounded& x, int64_t begin, int64_t end) {
  return {x.value.slice(1, begin, end), x.sd.slice(1, begin, end)};
}

struct ExactStep {
  Bounded mean, std;
};

// The step as export.cc's TorchScript writes it, in fp64, with the error's sd beside every value.
ExactStep StepExactly(const PosteriorWeights& w, const torch::Tensor& frame, const torch::Tensor& prev_action,
                      const torch::Tensor& s, const torch::Tensor& h, const torch::Tensor& c, const Rounding& r) {
  const int64_t D = w.latent_size, A = w.action_size, R = w.recurrent_size, H = w.hidden;
  // LSTM cell from an exact state: gates = W_ih [s, a] + b_ih + W_hh h + b_hh (n + 2 terms).
  const torch::Tensor sa = torch::cat({s, prev_action}, 1).to(torch::kDouble), hd = h.to(torch::kDouble);
  const torch::Tensor w_ih = Exact(w.lstm_w_ih, {4 * R, D + A}), w_hh = Exact(w.lstm_w_hh, {4 * R, R});
  const torch::Tensor b_ih = Exact(w.lstm_b_ih, {4 * R}), b_hh = Exact(w.lstm_b_hh, {4 * R});
  const Bounded gates{
      torch::linear(sa, w_ih, b_ih) + torch::linear(hd, w_hh, b_hh),
      std::sqrt(double(D + A + R + 2)) * kU *
          (torch::linear(sa.abs(), w_ih.abs(), b_ih.abs()) + torch::linear(hd.abs(), w_hh.abs(), b_hh.abs()))};
  const Bounded in = Sigmoid(Slice(gates, 0, R)), forget = Sigmoid(Slice(gates, R, 2 * R));
  const Bounded cand = Tanh(Slice(gates, 2 * R, 3 * R)), out = Sigmoid(Slice(gates, 3 * R, 4 * R));
  const torch::Tensor cd = c.to(torch::kDouble);
  // c' = sigmoid(f) c + sigmoid(i) tanh(g): two rounded products and a rounded sum (sqrt(3) u).
  const torch::Tensor fc = forget.value * cd, ig = in.value * cand.value;
  const Bounded c1{fc + ig, (cd.square() * forget.sd.square() + cand.value.square() * in.sd.square() +
                             in.value.square() * cand.sd.square() + 3 * kU * kU * (fc.abs() + ig.abs()).square())
                                .sqrt()};
  const Bounded tc = Tanh(c1);
  const torch::Tensor h1 = out.value * tc.value;
  const Bounded h_new{
      h1, (tc.value.square() * out.sd.square() + out.value.square() * tc.sd.square() + (kU * h1).square()).sqrt()};
  // Encoder: stride-2 convolutions and the features layer, each with its leaky ReLU.
  const torch::Tensor pixels = frame.to(torch::kDouble);
  Bounded x{pixels, r.input * pixels.abs()};
  int64_t in_channels = 3;
  for (size_t i = 0; i < w.channels.size(); ++i) {
    const int64_t out_channels = w.channels[i];
    x = LeakyRelu(Convolution(x, Exact(w.conv_w[i], {out_channels, in_channels, 3, 3}),
                              Exact(w.conv_b[i], {out_channels}), r.weights),
                  w.leaky_slope, r.outputs);
    in_channels = out_channels;
  }
  x = {x.value.flatten(1), x.sd.flatten(1)};
  const Bounded features = LeakyRelu(
      Affine(x, Exact(w.features_w, {H, x.value.size(1)}), Exact(w.features_b, {H}), r.weights), w.leaky_slope);
  // Head on [features, h, s, a]: s and a are exact.
  const Bounded head_in{torch::cat({features.value, h_new.value, sa}, 1),
                        torch::cat({features.sd, h_new.sd, torch::zeros_like(sa)}, 1)};
  const Bounded head = Affine(head_in, Exact(w.head_w, {2 * D, H + R + D + A}), Exact(w.head_b, {2 * D}), 0.0);
  const Bounded raw = Slice(head, D, 2 * D);
  // std = softplus(raw) + min_std: softplus's derivative is sigmoid(raw); one rounded sum.
  const Bounded soft = Function(raw, torch::softplus(raw.value), torch::sigmoid(raw.value));
  const torch::Tensor stddev = soft.value + w.min_std;
  return {Slice(head, 0, D), {stddev, Hypot(soft.sd, kU * stddev)}};
}

// The largest |a - b| / (kSigmas hypot(sd_a, sd_b)): a (the native step, its error sd_a) and b
// (libtorch's fp32 step, sd_b) are independent evaluations; two fp32 ones differ by sqrt(2) sd.
double Ratio(const float* a, const torch::Tensor& b, const Bounded& exact_a, const Bounded& exact_b) {
  const torch::Tensor mine = torch::from_blob(const_cast<float*>(a), b.sizes(), torch::kFloat).to(torch::kDouble);
  const torch::Tensor difference = (mine - b.to(torch::kDouble)).abs();
  return (difference / (kSigmas * Hypot(exact_a.sd, exact_b.sd)).clamp_min(kUnderflow)).max().item<double>();
}

}  // namespace

PosteriorWeights ReadPosteriorWeights(const torch::jit::Module& m, const nlohmann::json& model, int image_size,
                                      int latent_size, int action_size) {
  PosteriorWeights w;
  w.image_size = image_size, w.latent_size = latent_size, w.action_size = action_size;
  w.leaky_slope = model.at("leaky_slope").get<double>();
  w.min_std = model.at("min_std").get<double>();
  w.lstm_w_ih = Values(m, "lstm_w_ih"), w.lstm_w_hh = Values(m, "lstm_w_hh");
  w.lstm_b_ih = Values(m, "lstm_b_ih"), w.lstm_b_hh = Values(m, "lstm_b_hh");
  w.recurrent_size = int(m.attr("lstm_w_hh").toTensor().size(1));
  for (int i = 0; m.hasattr("conv" + std::to_string(i) + "_w"); ++i) {
    const std::string name = "conv" + std::to_string(i);
    w.channels.push_back(int(m.attr(name + "_w").toTensor().size(0)));
    w.conv_w.push_back(Values(m, name + "_w"));
    w.conv_b.push_back(Values(m, name + "_b"));
  }
  w.hidden = int(m.attr("features_w").toTensor().size(0));
  w.features_w = Values(m, "features_w"), w.features_b = Values(m, "features_b");
  w.head_w = Values(m, "head_w"), w.head_b = Values(m, "head_b");
  return w;
}

StepAgreement CompareSteps(torch::jit::Method& step, const c10::IValue& initial_state, NativePosterior& native,
                           const PosteriorWeights& w, const torch::Tensor& frames, const torch::Tensor& prev_actions) {
  torch::NoGradGuard no_grad;
  StepAgreement result;
  c10::IValue state = initial_state;
  for (int64_t t = 0; t < frames.size(0); ++t) {
    const torch::Tensor frame = frames[t].unsqueeze(0).to(torch::kFloat).contiguous();
    const torch::Tensor action = prev_actions[t].unsqueeze(0).to(torch::kFloat).contiguous();
    const auto elements = state.toTuple()->elements();
    const torch::Tensor s = elements[0].toTensor().contiguous(), h = elements[1].toTensor().contiguous(),
                        c = elements[2].toTensor().contiguous();
    native.SetState(s.data_ptr<float>(), h.data_ptr<float>(), c.data_ptr<float>());
    std::memcpy(native.input(), frame.data_ptr<float>(), sizeof(float) * size_t(frame.numel()));
    const float* mean = native.Step(action.data_ptr<float>());
    const auto out = step({frame, action, state}).toTuple();
    const torch::Tensor their_mean = out->elements()[0].toTensor().contiguous();
    const torch::Tensor their_std = out->elements()[1].toTensor().contiguous();
    const ExactStep reference = StepExactly(w, frame, action, s, h, c, Rounding{});
    const ExactStep mine = native.precision() == NativePrecision::kFp32
                               ? reference
                               : StepExactly(w, frame, action, s, h, c, RoundingOf(native.precision()));
    result.worst_ratio = std::max({result.worst_ratio, Ratio(mean, their_mean, mine.mean, reference.mean),
                                   Ratio(native.std(), their_std, mine.std, reference.std)});
    const torch::Tensor a =
        torch::from_blob(const_cast<float*>(mean), their_mean.sizes(), torch::kFloat).to(torch::kDouble);
    const torch::Tensor b = their_mean.to(torch::kDouble);
    result.worst_difference = std::max(result.worst_difference, (a - b).abs().max().item<double>());
    const double cosine =
        (a * b).sum().item<double>() / std::max(a.norm().item<double>() * b.norm().item<double>(), 1e-300);
    result.worst_cosine_distance = std::max(result.worst_cosine_distance, 1.0 - cosine);
    result.largest = std::max(result.largest, b.abs().max().item<double>());
    state = out->elements()[2];
    ++result.steps;
  }
  native.Reset();
  return result;
}

}  // namespace lslam::infer
