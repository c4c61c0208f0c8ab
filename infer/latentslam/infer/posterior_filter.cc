#include "latentslam/infer/posterior_filter.h"

#include <dlfcn.h>

#include <ATen/Parallel.h>
#include <spdlog/spdlog.h>
#include <torch/script.h>

#include <cstring>
#include <filesystem>
#include <optional>

#include "latentslam/infer/native_posterior.h"
#include "latentslam/infer/native_step_check.h"
#include "latentslam/infer/weights_checksum.h"
#include "latentslam/io/model_metadata.h"
#include "latentslam/util/errors.h"

namespace lslam::infer {

struct PosteriorFilter::Impl {
  ModelInfo info;
  torch::jit::Module module;
  std::optional<torch::jit::Method> step;
  c10::IValue initial, state;
  torch::Tensor action;  // [1, A], reused every frame
  torch::Tensor input;   // [1, 3, S, S], reused every frame
  double pixel_mean = 0.5, pixel_std = 0.25;
  std::vector<float> mean;          // the last descriptor
  std::vector<float> stddev;        // and its posterior std (libtorch path)
  std::vector<float> preprocessed;  // Preprocess's result, channel-major
  // Area resize: output row/column i averages input rows/columns [begin[i], end[i]), the windows
  // of adaptive_avg_pool2d, for the frame size they were made for.
  int window_height = -1, window_width = -1;
  std::vector<int> row_begin, row_end, col_begin, col_end;
  std::vector<uint32_t> rows_sum, prefix;  // PrepareInput's per-row buffers: width x 3, (width + 1) x 3

  std::unique_ptr<NativePosterior> native;  // set when the native backend runs the steps
  // Builds `native` from the module's weights (its encoder in bf16 if asked and the CPU can) and
  // keeps it when its steps agree with `step`'s.
  bool UseNative(bool bf16);
  void PrepareInput(const FrameView& f, float* out);  // the frame, preprocessed, into out (3 x S x S)
};

namespace {
[[noreturn]] void Bad(const std::string& path, const std::string& problem) { throw DataError(path + ": " + problem); }

}  // namespace

std::string DefaultModelPath() {
  const std::string relative = "models/lab/model.pt";
  // The prefix of the executable (bin/lslam-run) or of this library (lib/liblatentslam_infer.so,
  // also for the Python module, whose executable is python3).
  std::vector<std::filesystem::path> prefixes;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) prefixes.push_back(exe.parent_path().parent_path());
  Dl_info self{};
  if (::dladdr(reinterpret_cast<void*>(&DefaultModelPath), &self) != 0 && self.dli_fname != nullptr) {
    prefixes.push_back(std::filesystem::weakly_canonical(self.dli_fname, ec).parent_path().parent_path());
  }
  for (const auto& prefix : prefixes) {
    const auto installed = prefix / "share/latentslam" / relative;
    if (std::filesystem::exists(installed, ec)) return installed.string();
  }
  return std::string(LSLAM_SOURCE_DATA_DIR) + "/" + relative;
}

PosteriorFilter::PosteriorFilter(const std::string& path, PosteriorBackend backend) : impl_(std::make_unique<Impl>()) {
  Impl& d = *impl_;
  d.info.path = path;
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  try {
    d.module = torch::jit::load(path, c10::nullopt, extra);
  } catch (const c10::Error& e) {
    Bad(path, "not a TorchScript model (" + FirstLine(e.what_without_backtrace()) + ")");
  } catch (const std::exception& e) {  // TorchScript's own errors, e.g. an archive without its code
    Bad(path, "not a TorchScript model (" + FirstLine(e.what()) + ")");
  }
  d.module.eval();
  if (extra["metadata.json"].empty()) Bad(path, "metadata.json: missing (not exported by lslam-train?)");
  const ModelMetadata meta = ParseModelMetadata(extra["metadata.json"], path);
  d.info.metadata = nlohmann::json::parse(extra["metadata.json"]);  // as written, all its keys
  d.info.image_size = meta.image_size;
  d.info.latent_size = meta.latent_size;
  d.info.action_size = meta.action_size;
  d.info.action_names = meta.action_names;
  d.pixel_mean = meta.normalisation.mean;
  d.pixel_std = meta.normalisation.std;
  VerifyModelChecksum(d.module, d.info.metadata, path);  // the weights and metadata.json
  for (const char* method : {"initial_state", "step"}) {
    if (!d.module.find_method(method)) Bad(path, std::string("no method ") + method + "() (not a posterior filter)");
  }
  d.step = d.module.get_method("step");
  d.action = torch::zeros({1, d.info.action_size});
  d.input = torch::zeros({1, 3, d.info.image_size, d.info.image_size});
  // Dry run: the model must take the metadata's input and give the metadata's latent size.
  try {
    torch::NoGradGuard no_grad;
    d.initial = d.module.get_method("initial_state")({});
    const auto frame = torch::zeros({1, 3, d.info.image_size, d.info.image_size});
    const auto out = (*d.step)({frame, d.action, d.initial}).toTuple();
    const auto mean = out->elements()[0].toTensor();
    if (mean.dim() != 2 || mean.size(1) != d.info.latent_size) {
      Bad(path, "metadata.json: latent_size " + std::to_string(d.info.latent_size) + " but the model outputs " +
                    std::to_string(mean.dim() == 2 ? mean.size(1) : -1));
    }
  } catch (const DataError&) {
    throw;
  } catch (
      const std::exception& e) {  // c10::Error, or the TorchScript interpreter's traceback (its last line says why)
    const auto* c10 = dynamic_cast<const c10::Error*>(&e);
    std::string why = c10 != nullptr ? FirstLine(c10->what_without_backtrace()) : e.what();
    why = why.substr(0, why.find_last_not_of("\n ") + 1);
    Bad(path, "the model does not run on a " + std::to_string(d.info.image_size) + "x" +
                  std::to_string(d.info.image_size) + " frame with " + std::to_string(d.info.action_size) +
                  " actions as its metadata says (" + why.substr(why.rfind('\n') + 1) + ")");
  }
  d.state = d.initial;
  d.mean.resize(size_t(d.info.latent_size));
  d.stddev.assign(size_t(d.info.latent_size), 0.0f);
  d.info.backend = "libtorch";
  if (backend != PosteriorBackend::kLibtorch && d.UseNative(backend == PosteriorBackend::kNativeBf16)) {
    d.info.backend = d.native->precision() == NativePrecision::kBf16 ? "native_bf16" : "native";
    d.step.reset();  // the TorchScript module is not needed any more: free it
    d.module = torch::jit::Module();
    return;
  }
  // Freeze the weights into the graph and let libtorch fuse and pick its oneDNN kernels for
  // inference (what torch.jit.optimize_for_inference does); keep the plain module if that fails.
  try {
    torch::jit::Module frozen =
        torch::jit::freeze(d.module, std::vector<std::string>{"forward", "step", "initial_state"});
    d.module = torch::jit::optimize_for_inference(frozen, {"step"});
    // forward (= step) is the method libtorch's C++ freeze also runs its frozen-graph
    // optimisations on, so the filter calls it.
    d.step = d.module.get_method("forward");
  } catch (const c10::Error& e) {
    d.step = d.module.get_method("step");
  }
}

bool PosteriorFilter::Impl::UseNative(bool bf16) {
  PosteriorWeights weights;
  try {
    weights = ReadPosteriorWeights(module, info.metadata.at("config").at("model"), info.image_size, info.latent_size,
                                   info.action_size);
    if (bf16) {
      try {
        native = std::make_unique<NativePosterior>(weights, NativePrecision::kBf16);
      } catch (const std::exception& e) {  // dnnl::error: no bf16 primitive here
        spdlog::warn("{}: this CPU has no bf16 kernels for the native step ({}); running it in fp32", info.path,
                     FirstLine(e.what()));
      }
    }
    if (!native) native = std::make_unique<NativePosterior>(weights);
  } catch (const std::exception& e) {
    spdlog::warn("{}: not the posterior the native backend implements ({}); running it through libtorch", info.path,
                 FirstLine(e.what()));
    return false;
  }
  // Three steps on the same made-up frames and commands through both, judged by the rule of
  // native_step_check.h (the one the tests use): the native backend runs only when it computes
  // what the archive's own code does, to fp32 rounding, on any CPU.
  const auto gen = at::detail::createCPUGenerator(7);
  const auto frames = at::randn({3, 3, info.image_size, info.image_size}, gen);
  const auto prev_actions = at::randn({3, info.action_size}, gen);
  const StepAgreement agreement = CompareSteps(*step, initial, *native, weights, frames, prev_actions);
  if (!agreement.agrees()) {
    spdlog::warn(
        "{}: the native backend's step differs from libtorch's by {:.3g}, {:.3g} times what {} rounding "
        "explains; running it through libtorch",
        info.path, agreement.worst_difference, agreement.worst_ratio, PrecisionName(native->precision()));
    native.reset();
    return false;
  }
  spdlog::debug(
      "{}: native step (largest difference from libtorch {:.2g}, {:.2g} of the {} rounding bound), "
      "oneDNN kernels: {}",
      info.path, agreement.worst_difference, agreement.worst_ratio, PrecisionName(native->precision()),
      native->kernels());
  return true;
}

PosteriorFilter::~PosteriorFilter() = default;

void PosteriorFilter::CheckActions(const std::vector<std::string>& names, const std::string& source) const {
  const ModelInfo& m = impl_->info;
  if (int(names.size()) != m.action_size) {
    throw DataError(source + ": gives " + std::to_string(names.size()) + " actions per frame but the model " + m.path +
                    " expects " + std::to_string(m.action_size));
  }
  if (names != m.action_names) {
    const auto list = [](const std::vector<std::string>& v) {
      std::string s;
      for (const auto& n : v) s += (s.empty() ? "" : ", ") + n;
      return s;
    };
    throw DataError(source + ": gives the actions (" + list(names) + ") but the model " + m.path + " was trained on (" +
                    list(m.action_names) + ")");
  }
}

int PosteriorFilter::size() const { return impl_->info.latent_size; }
const ModelInfo& PosteriorFilter::info() const { return impl_->info; }
void PosteriorFilter::Reset() {
  impl_->state = impl_->initial;
  if (impl_->native) impl_->native->Reset();
}

namespace {
// adaptive_avg_pool2d's windows along one axis: [floor(i n / s), ceil((i + 1) n / s)).
void Windows(int n, int s, std::vector<int>& begin, std::vector<int>& end) {
  begin.resize(size_t(s));
  end.resize(size_t(s));
  for (int i = 0; i < s; ++i) {
    begin[size_t(i)] = int((int64_t(i) * n) / s);
    end[size_t(i)] = int(((int64_t(i) + 1) * n + s - 1) / s);
  }
}
}  // namespace

void PosteriorFilter::Impl::PrepareInput(const FrameView& f, float* out) {
  // The preprocessing contract (lib/latentslam/io/model_metadata.h): area resize (the windows of
  // adaptive_avg_pool2d), scale to [0, 1], normalise: straight from the interleaved uint8 frame
  // into the channel-major input. Each output's window sum is an integer, exact in any order: per
  // output row, the window's input rows are added column by column (one vectorised pass per row),
  // then prefix sums along the row give every column window's sum as one difference.
  const int side = int(info.image_size);
  if (f.height != window_height || f.width != window_width) {
    Windows(f.height, side, row_begin, row_end);
    Windows(f.width, side, col_begin, col_end);
    window_height = f.height, window_width = f.width;
    rows_sum.assign(size_t(f.width) * 3, 0);
    prefix.assign((size_t(f.width) + 1) * 3, 0);
  }
  const float scale = float(1.0 / (255.0 * pixel_std)), shift = float(pixel_mean / pixel_std);
  const size_t plane = size_t(side) * size_t(side), row_values = size_t(f.width) * 3;
  // Not aliased (uint8_t may alias anything, which would keep the row sums from vectorising).
  uint32_t* __restrict acc = rows_sum.data();
  uint32_t* __restrict pre = prefix.data();
  for (int y = 0; y < side; ++y) {
    const int r0 = row_begin[size_t(y)], r1 = row_end[size_t(y)];
    std::fill(acc, acc + row_values, 0u);
    for (int r = r0; r < r1; ++r) {
      const uint8_t* __restrict p = f.rgb + size_t(r) * row_values;
      for (size_t i = 0; i < row_values; ++i) acc[i] += p[i];
    }
    uint32_t run[3] = {0, 0, 0};  // pre[3c + ch]: the sum of columns < c
    for (size_t c = 0; c < size_t(f.width); ++c) {
      for (size_t ch = 0; ch < 3; ++ch) pre[3 * c + 3 + ch] = run[ch] += acc[3 * c + ch];
    }
    for (int x = 0; x < side; ++x) {
      const int c0 = col_begin[size_t(x)], c1 = col_end[size_t(x)];
      const float inv = 1.0f / float((r1 - r0) * (c1 - c0));
      const size_t at = size_t(y) * size_t(side) + size_t(x);
      for (int ch = 0; ch < 3; ++ch) {
        const uint32_t sum = pre[size_t(c1) * 3 + size_t(ch)] - pre[size_t(c0) * 3 + size_t(ch)];
        out[size_t(ch) * plane + at] = float(sum) * inv * scale - shift;
      }
    }
  }
}

const float* PosteriorFilter::Preprocess(const FrameView& f) {
  Impl& d = *impl_;
  d.PrepareInput(f, d.input.data_ptr<float>());
  d.preprocessed.assign(d.input.data_ptr<float>(), d.input.data_ptr<float>() + d.input.numel());
  return d.preprocessed.data();
}

const float* PosteriorFilter::Encode(const FrameView& f) {
  Impl& d = *impl_;
  const bool has_action = f.prev_action != nullptr && f.action_size == d.info.action_size;
  if (d.native) {
    d.PrepareInput(f, d.native->input());
    return d.native->Step(has_action ? f.prev_action : nullptr);
  }
  c10::InferenceMode inference;
  d.PrepareInput(f, d.input.data_ptr<float>());
  const torch::Tensor& frame = d.input;
  if (has_action) {
    std::memcpy(d.action.data_ptr<float>(), f.prev_action, sizeof(float) * size_t(f.action_size));
  } else {
    d.action.zero_();
  }
  const auto out = (*d.step)({frame, d.action, d.state}).toTuple();
  d.state = out->elements()[2];
  const auto mean = out->elements()[0].toTensor().contiguous();
  std::memcpy(d.mean.data(), mean.data_ptr<float>(), sizeof(float) * d.mean.size());
  const auto stddev = out->elements()[1].toTensor().contiguous();
  std::memcpy(d.stddev.data(), stddev.data_ptr<float>(), sizeof(float) * d.stddev.size());
  return d.mean.data();
}

const float* PosteriorFilter::uncertainty() const {
  return impl_->native ? impl_->native->std() : impl_->stddev.data();
}

}  // namespace lslam::infer
