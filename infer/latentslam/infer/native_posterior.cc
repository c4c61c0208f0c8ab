#include "latentslam/infer/native_posterior.h"

#include <oneapi/dnnl/dnnl.hpp>

#include <cmath>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <unordered_map>

namespace lslam::infer {
namespace {

using dnnl::memory;
using Tag = memory::format_tag;
constexpr auto kF32 = memory::data_type::f32;
constexpr auto kBf16 = memory::data_type::bf16;

std::string Shape(const std::string& name, size_t got, size_t want) {
  return name + " holds " + std::to_string(got) + " values where the shapes need " + std::to_string(want);
}

void Expect(const std::string& name, const std::vector<float>& v, size_t want) {
  if (v.size() != want) throw std::invalid_argument(Shape(name, v.size(), want));
}

}  // namespace

struct NativePosterior::Impl {
  struct Call {
    dnnl::primitive primitive;
    std::unordered_map<int, memory> args;
  };

  dnnl::engine engine{dnnl::engine::kind::cpu, 0};
  dnnl::stream stream{engine};
  int S = 0, D = 0, A = 0, R = 0, H = 0;
  float min_std = 0;
  NativePrecision precision = NativePrecision::kFp32;
  std::vector<float> frame;     // 3 x S x S, what input() returns
  std::vector<float> lstm_in;   // [s, a, h]: the LSTM cell's input and previous output
  std::vector<float> gates;     // 4R: i, f, g, o as torch.lstm_cell orders them
  std::vector<float> c;         // R: the cell state
  std::vector<float> head_in;   // [features, h, s, a]: the head's input
  std::vector<float> head_out;  // [mean, raw std]
  std::vector<float> mean, stddev;
  std::optional<Call> reorder_frame;             // the frame into the first convolution's layout, if it differs
  std::vector<Call> gates_calls, encoder_calls;  // the LSTM's inner product; convolutions, features, head
  std::vector<std::string> kernels;

  // Weights (or a bias) given in `user` layout, reordered once into `want`.
  memory Pack(const memory::desc& want, const memory::dims& dims, Tag user, const float* data) {
    memory given({dims, kF32, user}, engine, const_cast<float*>(data));
    memory packed(want, engine);
    dnnl::reorder(given, packed).execute(stream, given, packed);
    stream.wait();
    return packed;
  }

  static dnnl::primitive_attr LeakyRelu(std::optional<float> slope) {
    dnnl::primitive_attr attr;
    if (slope) {
      dnnl::post_ops ops;
      ops.append_eltwise(1.0f, dnnl::algorithm::eltwise_relu, *slope, 0.0f);
      attr.set_post_ops(ops);
    }
    return attr;
  }

  // y = W x + b (then the leaky ReLU, if any) from `src` into `dst`; W given [out, in...] as `wtag`,
  // kept in the source's type (bf16 weights for a bf16 source).
  void InnerProduct(std::vector<Call>& calls, const memory& src, const memory& dst, memory::dims wdims, Tag wtag,
                    const float* w, const float* b, std::optional<float> slope) {
    const memory::desc wany(wdims, src.get_desc().data_type(), Tag::any);
    const memory::desc bias({wdims[0]}, kF32, Tag::x);
    const dnnl::inner_product_forward::desc d(dnnl::prop_kind::forward_inference, src.get_desc(), wany, bias,
                                              dst.get_desc());
    const dnnl::inner_product_forward::primitive_desc pd(d, LeakyRelu(slope), engine);
    kernels.push_back(pd.impl_info_str());
    calls.push_back({dnnl::inner_product_forward(pd),
                     {{DNNL_ARG_SRC, src},
                      {DNNL_ARG_WEIGHTS, Pack(pd.weights_desc(), wdims, wtag, w)},
                      {DNNL_ARG_BIAS, Pack(pd.bias_desc(), {wdims[0]}, Tag::x, b)},
                      {DNNL_ARG_DST, dst}}});
  }
};

NativePosterior::NativePosterior(const PosteriorWeights& w, NativePrecision precision)
    : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.precision = precision;
  const auto encoder_type = precision == NativePrecision::kBf16 ? kBf16 : kF32;
  d.S = w.image_size, d.D = w.latent_size, d.A = w.action_size, d.R = w.recurrent_size, d.H = w.hidden;
  d.min_std = float(w.min_std);
  const size_t D = size_t(d.D), A = size_t(d.A), R = size_t(d.R), H = size_t(d.H);
  if (d.S <= 0 || d.D <= 0 || d.A <= 0 || d.R <= 0 || d.H <= 0 || w.channels.empty() ||
      w.conv_w.size() != w.channels.size() || w.conv_b.size() != w.channels.size() ||
      d.S % (1 << w.channels.size()) != 0) {
    throw std::invalid_argument("the sizes (image, latent, action, recurrent, hidden, convolutions) do not fit");
  }
  Expect("lstm_w_ih", w.lstm_w_ih, 4 * R * (D + A));
  Expect("lstm_w_hh", w.lstm_w_hh, 4 * R * R);
  Expect("lstm_b_ih", w.lstm_b_ih, 4 * R);
  Expect("lstm_b_hh", w.lstm_b_hh, 4 * R);
  d.frame.assign(3 * size_t(d.S) * size_t(d.S), 0.0f);
  d.lstm_in.assign(D + A + R, 0.0f);
  d.gates.assign(4 * R, 0.0f);
  d.c.assign(R, 0.0f);
  d.head_in.assign(H + R + D + A, 0.0f);
  d.head_out.assign(2 * D, 0.0f);
  d.mean.assign(D, 0.0f);
  d.stddev.assign(D, 0.0f);
  const auto plain = [&](std::vector<float>& v, int64_t n) {
    return memory({{1, n}, kF32, Tag::nc}, d.engine, v.data());
  };

  // The LSTM cell's gates as one inner product on [s, a, h]: W = [W_ih | W_hh], b = b_ih + b_hh.
  std::vector<float> lstm_w(4 * R * (D + A + R)), lstm_b(4 * R);
  for (size_t row = 0; row < 4 * R; ++row) {
    std::memcpy(&lstm_w[row * (D + A + R)], &w.lstm_w_ih[row * (D + A)], sizeof(float) * (D + A));
    std::memcpy(&lstm_w[row * (D + A + R) + D + A], &w.lstm_w_hh[row * R], sizeof(float) * R);
    lstm_b[row] = w.lstm_b_ih[row] + w.lstm_b_hh[row];
  }
  d.InnerProduct(d.gates_calls, plain(d.lstm_in, int64_t(D + A + R)), plain(d.gates, int64_t(4 * R)),
                 {int64_t(4 * R), int64_t(D + A + R)}, Tag::oi, lstm_w.data(), lstm_b.data(), std::nullopt);

  // The encoder: 3x3 stride-2 convolutions with the leaky ReLU fused, in oneDNN's own layouts.
  const float slope = float(w.leaky_slope);
  memory user_frame({{1, 3, d.S, d.S}, kF32, Tag::nchw}, d.engine, d.frame.data());
  memory src = user_frame;
  int64_t side = d.S, in = 3;
  for (size_t i = 0; i < w.channels.size(); ++i) {
    const int64_t out = w.channels[i];
    Expect("conv" + std::to_string(i) + "_w", w.conv_w[i], size_t(out * in * 9));
    Expect("conv" + std::to_string(i) + "_b", w.conv_b[i], size_t(out));
    const memory::dims wdims = {out, in, 3, 3};
    const dnnl::convolution_forward::desc cd(
        dnnl::prop_kind::forward_inference, dnnl::algorithm::convolution_direct,
        memory::desc({1, in, side, side}, encoder_type, Tag::any), memory::desc(wdims, encoder_type, Tag::any),
        memory::desc({out}, kF32, Tag::x), memory::desc({1, out, side / 2, side / 2}, encoder_type, Tag::any), {2, 2},
        {1, 1}, {1, 1});
    const dnnl::convolution_forward::primitive_desc pd(cd, Impl::LeakyRelu(slope), d.engine);
    d.kernels.push_back(pd.impl_info_str());
    if (i == 0 && pd.src_desc() != user_frame.get_desc()) {
      src = memory(pd.src_desc(), d.engine);
      d.reorder_frame = Impl::Call{dnnl::reorder(user_frame, src), {{DNNL_ARG_FROM, user_frame}, {DNNL_ARG_TO, src}}};
    }
    memory dst(pd.dst_desc(), d.engine);
    d.encoder_calls.push_back({dnnl::convolution_forward(pd),
                               {{DNNL_ARG_SRC, src},
                                {DNNL_ARG_WEIGHTS, d.Pack(pd.weights_desc(), wdims, Tag::oihw, w.conv_w[i].data())},
                                {DNNL_ARG_BIAS, d.Pack(pd.bias_desc(), {out}, Tag::x, w.conv_b[i].data())},
                                {DNNL_ARG_DST, dst}}});
    src = dst, in = out, side /= 2;
  }
  // Features: flatten (C, h, w) as torch.flatten does, i.e. the weights [H, C, h, w]; straight
  // into the head's input.
  Expect("features_w", w.features_w, H * size_t(in * side * side));
  Expect("features_b", w.features_b, H);
  d.InnerProduct(d.encoder_calls, src, memory({{1, int64_t(H)}, kF32, Tag::nc}, d.engine, d.head_in.data()),
                 {int64_t(H), in, side, side}, Tag::oihw, w.features_w.data(), w.features_b.data(), slope);
  Expect("head_w", w.head_w, 2 * D * (H + R + D + A));
  Expect("head_b", w.head_b, 2 * D);
  d.InnerProduct(d.encoder_calls, plain(d.head_in, int64_t(H + R + D + A)), plain(d.head_out, int64_t(2 * D)),
                 {int64_t(2 * D), int64_t(H + R + D + A)}, Tag::oi, w.head_w.data(), w.head_b.data(), std::nullopt);
}

NativePosterior::~NativePosterior() = default;

float* NativePosterior::input() { return impl_->frame.data(); }
const float* NativePosterior::std() const { return impl_->stddev.data(); }

void NativePosterior::Reset() {
  Impl& d = *impl_;
  std::fill(d.lstm_in.begin(), d.lstm_in.end(), 0.0f);
  std::fill(d.c.begin(), d.c.end(), 0.0f);
}

void NativePosterior::SetState(const float* s, const float* h, const float* c) {
  Impl& d = *impl_;
  std::memcpy(d.lstm_in.data(), s, sizeof(float) * size_t(d.D));
  std::memcpy(d.lstm_in.data() + d.D + d.A, h, sizeof(float) * size_t(d.R));
  std::memcpy(d.c.data(), c, sizeof(float) * size_t(d.R));
}

NativePrecision NativePosterior::precision() const { return impl_->precision; }

std::string NativePosterior::kernels() const {
  std::string s;
  for (const auto& k : impl_->kernels) s += (s.empty() ? "" : ", ") + k;
  return s;
}

const float* NativePosterior::Step(const float* prev_action) {
  Impl& d = *impl_;
  float* a = d.lstm_in.data() + d.D;
  if (prev_action != nullptr) {
    std::memcpy(a, prev_action, sizeof(float) * size_t(d.A));
  } else {
    std::fill(a, a + d.A, 0.0f);
  }
  for (auto& call : d.gates_calls) call.primitive.execute(d.stream, call.args);
  d.stream.wait();
  // h, c = lstm_cell(...): c = sigmoid(f) c + sigmoid(i) tanh(g), h = sigmoid(o) tanh(c), with
  // libm's exp and tanh (the recurrence carries any rounding forward frame after frame).
  const auto sigmoid = [](float x) { return 1.0f / (1.0f + std::exp(-x)); };
  const float* g = d.gates.data();
  float* h = d.head_in.data() + d.H;
  for (int k = 0; k < d.R; ++k) {
    float& c = d.c[size_t(k)];
    c = sigmoid(g[d.R + k]) * c + sigmoid(g[k]) * std::tanh(g[2 * d.R + k]);
    h[k] = sigmoid(g[3 * d.R + k]) * std::tanh(c);
  }
  std::memcpy(d.head_in.data() + d.H + d.R, d.lstm_in.data(), sizeof(float) * size_t(d.D + d.A));  // s, a
  if (d.reorder_frame) d.reorder_frame->primitive.execute(d.stream, d.reorder_frame->args);
  for (auto& call : d.encoder_calls) call.primitive.execute(d.stream, call.args);
  d.stream.wait();
  // mean, softplus(raw) + min_std (softplus as torch's: x itself above 20).
  for (int k = 0; k < d.D; ++k) {
    const float raw = d.head_out[size_t(d.D + k)];
    d.mean[size_t(k)] = d.head_out[size_t(k)];
    d.stddev[size_t(k)] = (raw > 20.0f ? raw : std::log1p(std::exp(raw))) + d.min_std;
  }
  // The next step's state: s = mean, h.
  std::memcpy(d.lstm_in.data(), d.mean.data(), sizeof(float) * size_t(d.D));
  std::memcpy(d.lstm_in.data() + d.D + d.A, h, sizeof(float) * size_t(d.R));
  return d.mean.data();
}

}  // namespace lslam::infer
