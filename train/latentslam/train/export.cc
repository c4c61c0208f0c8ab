#include "latentslam/train/export.h"

#include <spdlog/spdlog.h>
#include <torch/script.h>

#include <optional>
#include <sstream>

#include "latentslam/infer/weights_checksum.h"
#include "latentslam/io/flight.h"
#include "latentslam/train/checkpoint.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"

namespace lslam::train {
namespace fs = std::filesystem;

std::string PosteriorScriptSource(const ModelOptions& m) {
  std::ostringstream s;
  s.precision(17);
  s << "def initial_state(self) -> Tuple[Tensor, Tensor, Tensor]:\n"
    << "    return (torch.zeros([1, " << m.latent_size << "]), torch.zeros([1, " << m.prior_hidden
    << "]), torch.zeros([1, " << m.prior_hidden << "]))\n\n"
    << "def preprocess(self, rgb: Tensor) -> Tensor:\n"
    << "    x = rgb.permute([2, 0, 1]).unsqueeze(0).float() / 255.0\n"
    << "    x = torch.adaptive_avg_pool2d(x, [" << m.image_size << ", " << m.image_size << "])\n"
    << "    return (x - " << m.pixel_mean << ") / " << m.pixel_std << "\n\n"
    << "def step(self, frame: Tensor, prev_action: Tensor, state: Tuple[Tensor, Tensor, Tensor]) "
       "-> Tuple[Tensor, Tensor, Tuple[Tensor, Tensor, Tensor]]:\n"
    << "    s, h, c = state\n"
    << "    h, c = torch.lstm_cell(torch.cat([s, prev_action], 1), [h, c], self.lstm_w_ih, "
       "self.lstm_w_hh, self.lstm_b_ih, self.lstm_b_hh)\n"
    << "    x = frame\n";
  for (size_t i = 0; i < m.encoder_channels.size(); ++i) {
    s << "    x = torch.leaky_relu(torch.conv2d(x, self.conv" << i << "_w, self.conv" << i << "_b, [2, 2], [1, 1]), "
      << m.leaky_slope << ")\n";
  }
  s << "    x = torch.leaky_relu(torch.linear(torch.flatten(x, 1), "
       "self.features_w, self.features_b), "
    << m.leaky_slope << ")\n"
    << "    out = torch.linear(torch.cat([x, h, s, prev_action], 1), self.head_w, self.head_b)\n"
    << "    mean, raw = torch.chunk(out, 2, 1)\n"
    << "    std = torch.softplus(raw) + " << m.min_std << "\n"
    << "    return mean, std, (mean, h, c)\n\n"
    // forward = step, so torch.jit.optimize_for_inference (which wants a forward) applies.
    << "def forward(self, frame: Tensor, prev_action: Tensor, state: Tuple[Tensor, Tensor, Tensor]) "
       "-> Tuple[Tensor, Tensor, Tuple[Tensor, Tensor, Tensor]]:\n"
    << "    return self.step(frame, prev_action, state)\n";
  return s.str();
}

namespace {

// Writes `module` with its metadata, stamped with the checksum of both, atomically to `out`.
void SaveModel(const torch::jit::Module& module, ModelMetadata metadata, const fs::path& out) {
  metadata.weights_checksum = infer::ModelChecksum(module, ToJson(metadata));
  torch::jit::ExtraFilesMap extra{{"metadata.json", ToJson(metadata).dump(2)}};
  // In memory first, as checkpoints are (checkpoint.cc): a full disk is then an error, not an abort.
  std::ostringstream bytes;
  module.save(bytes, extra);
  WriteFileAtomically(out, bytes.str());
}

}  // namespace

std::vector<std::pair<std::string, torch::Tensor>> PosteriorParameters(StateSpaceModel& model) {
  std::vector<std::pair<std::string, torch::Tensor>> p;
  auto& cell = model->prior->cell;
  p.emplace_back("lstm_w_ih", cell->weight_ih);
  p.emplace_back("lstm_w_hh", cell->weight_hh);
  p.emplace_back("lstm_b_ih", cell->bias_ih);
  p.emplace_back("lstm_b_hh", cell->bias_hh);
  auto& post = model->posterior;
  for (size_t i = 0; i < post->convs->size(); ++i) {
    auto conv = (*post->convs)[i]->as<torch::nn::Conv2d>();
    p.emplace_back("conv" + std::to_string(i) + "_w", conv->weight);
    p.emplace_back("conv" + std::to_string(i) + "_b", conv->bias);
  }
  p.emplace_back("features_w", post->features->weight);
  p.emplace_back("features_b", post->features->bias);
  p.emplace_back("head_w", post->head->weight);
  p.emplace_back("head_b", post->head->bias);
  return p;
}

void ExportPosterior(StateSpaceModel& model, ModelMetadata metadata, const std::filesystem::path& out) {
  torch::NoGradGuard no_grad;
  const ModelOptions& m = model->options;
  torch::jit::Module module("LatentPosterior");
  for (const auto& [name, t] : PosteriorParameters(model)) {
    module.register_parameter(name, t.detach().clone().contiguous(), /*is_buffer=*/false);
  }
  module.define(PosteriorScriptSource(m));
  module.eval();

  metadata.format = kModelFormatName;
  metadata.version = kModelFormatVersion;
  metadata.image_size = m.image_size;
  metadata.latent_size = m.latent_size;
  metadata.action_size = m.action_size;
  metadata.recurrent_size = m.prior_hidden;
  metadata.normalisation = ImageNormalisation{};
  metadata.normalisation.mean = m.pixel_mean;
  metadata.normalisation.std = m.pixel_std;
  // The native step (infer/native_posterior.h) reads the leaky slope and min_std from here.
  if (!metadata.config.contains("model")) metadata.config["model"] = config::ToJson(m);
  SaveModel(module, std::move(metadata), out);
}

ModelMetadata ExportMetadata(const TrainConfig& c, int64_t step) {
  ModelMetadata meta;
  meta.config = config::ToJson(c);
  meta.flights = c.data.flights;
  meta.step = step;
  meta.action_names = DefaultActionNames();
  for (const std::string& flight : c.data.flights) {  // the first flight with commands names them
    try {
      const FlightReader f(flight);
      if (!HasCommands(f.tracks())) continue;
      meta.action_names = f.tracks().action_names;
      return meta;
    } catch (const DataError& e) {
      spdlog::warn("action names: {}; writing the default names", e.what());
      return meta;
    }
  }
  if (!c.data.flights.empty()) spdlog::warn("action names: no flight has commands; writing the default names");
  return meta;
}

VerifiedModel LoadVerifiedModel(const fs::path& model) {
  torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
  std::optional<torch::jit::Module> module;
  try {
    module = torch::jit::load(model.string(), c10::nullopt, extra);
  } catch (const std::exception& e) {
    throw DataError(model.string() + ": not a TorchScript model");
  }
  auto j = nlohmann::json::parse(extra["metadata.json"], nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) throw DataError(model.string() + ": metadata.json: not a JSON object");
  infer::VerifyModelChecksum(*module, j, model.string());
  return {std::move(*module), std::move(j)};
}

void ExportWithCalibration(const fs::path& model, const ModelCalibration& calibration, const fs::path& out) {
  VerifiedModel v = LoadVerifiedModel(model);
  ModelMetadata m = ModelMetadata::FromJson(v.metadata, model.string());
  m.calibration = calibration;
  SaveModel(v.module, std::move(m), out);
}

void ExportCheckpoint(const fs::path& source, const fs::path& out) {
  if (!fs::is_directory(source)) {  // an exported model.pt: its module as it is, with today's checksum
    torch::jit::ExtraFilesMap extra{{"metadata.json", ""}};
    std::optional<torch::jit::Module> module;
    try {
      module = torch::jit::load(source.string(), c10::nullopt, extra);
    } catch (const c10::Error&) {      // not a TorchScript archive: a checkpoint
    } catch (const std::exception&) {  // TorchScript's own errors: not a model either
    }
    if (module && !extra["metadata.json"].empty()) {
      auto j = nlohmann::json::parse(extra["metadata.json"], nullptr, /*allow_exceptions=*/false);
      if (!j.is_object()) throw DataError(source.string() + ": metadata.json: not a JSON object");
      if (!j.contains("weights_checksum")) {  // exported before checksums: nothing to verify
        spdlog::warn("{}: no checksum; stamping one over the weights and metadata as they are", source.string());
        j["weights_checksum"] = "";
      } else if (j["weights_checksum"] == infer::WeightsOnlyChecksum(*module)) {
        // Exported when the checksum covered the weights only: they are verified, the metadata
        // is taken as it is.
        spdlog::warn("{}: its checksum covers the weights only; stamping one over its metadata too", source.string());
      } else {
        infer::VerifyModelChecksum(*module, j, source.string());  // a damaged model is not re-stamped
      }
      SaveModel(*module, ModelMetadata::FromJson(j, source.string()), out);
      return;
    }
  }
  const fs::path ckpt = fs::is_directory(source) ? CheckpointPath(source) : source;
  config::Document doc;  // the config first: the model's shapes come from it
  doc.json = nlohmann::json::parse(ReadCheckpointConfig(ckpt));
  doc.origin.file = ckpt.string() + " (config)";
  const TrainConfig c = config::Parse<TrainConfig>(doc);
  StateSpaceModel model(c.model);
  const Progress p = LoadCheckpoint(ckpt, model, nullptr);
  ExportPosterior(model, ExportMetadata(c, p.step), out);
}

}  // namespace lslam::train
