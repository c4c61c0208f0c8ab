#include "view_cells_setup.h"

#include <spdlog/fmt/ranges.h>
#include <spdlog/spdlog.h>

#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/model_metadata.h"
#include "latentslam/slam/latent_view_cells.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/util/errors.h"

namespace lslam::app {

namespace {

// The model's calibration, for the view-cell keys the config leaves at their defaults.
void ApplyCalibration(SlamConfig& config, const config::Document& doc, const infer::ModelInfo& model) {
  const auto calibration = ModelMetadata::FromJson(model.metadata, model.path).calibration;
  if (!calibration) return;
  const nlohmann::json& given = doc.json.contains("view_cells") ? doc.json["view_cells"] : nlohmann::json::object();
  LatentViewCellOptions& o = config.view_cells.latent;
  std::vector<std::string> used;
  if (!given.contains("latent_threshold")) {
    o.threshold = calibration->latent_threshold;
    used.push_back(fmt::format("threshold {:.4f}", o.threshold));
  }
  if (!given.contains("latent_max_uncertainty")) {
    o.max_uncertainty = calibration->latent_max_uncertainty;
    used.push_back(fmt::format("uncertainty limit {:.4f}", o.max_uncertainty));
  }
  if (!used.empty()) spdlog::info("view cells: {} from the model's calibration", fmt::join(used, ", "));
}

infer::PosteriorBackend BackendOf(PosteriorStep step) {
  switch (step) {
    case PosteriorStep::kNativeBf16:
      return infer::PosteriorBackend::kNativeBf16;
    case PosteriorStep::kLibtorch:
      return infer::PosteriorBackend::kLibtorch;
    case PosteriorStep::kNative:
      break;
  }
  return infer::PosteriorBackend::kNative;
}

}  // namespace

ViewCellsSetup MakeViewCells(SlamConfig& config, const config::Document& doc, const std::string& model,
                             const std::vector<std::string>& action_names, const std::string& source, int64_t frames) {
  const config::Origin& origin = doc.origin;
  ViewCellsSetup s;
  if (config.view_cells.kind != ViewCellKind::kLatent) {
    if (frames > 0) {
      const std::string width = origin.Where("view_cells.template_width");
      const std::string height = origin.Where("view_cells.template_height");
      CheckTemplateBudget(config.view_cells.templates, static_cast<double>(frames),
                          width == height ? width : width + ", " + height);
    }
    s.cells = std::make_unique<TemplateViewCells>(config.view_cells.templates);
    return s;
  }
  s.model = model.empty() ? infer::DefaultModelPath() : model;
  s.posterior = std::make_unique<infer::PosteriorFilter>(s.model, BackendOf(config.view_cells.posterior));
  if (!action_names.empty()) {
    try {
      s.posterior->CheckActions(action_names, source);
    } catch (const DataError& e) {  // the way out, for a user whose recording has other commands
      throw DataError(std::string(e.what()) + "; lslam-run --actions none runs the model on zero commands instead");
    }
  } else {
    spdlog::warn("the source gives no actions: the posterior gets zero commands");
  }
  spdlog::info("model: {} ({}x{} input, {}-d latent), {} step, {} inference thread(s)", s.model,
               s.posterior->info().image_size, s.posterior->info().image_size, s.posterior->info().latent_size,
               s.posterior->info().backend, infer::TorchThreads());
  ApplyCalibration(config, doc, s.posterior->info());
  s.cells = std::make_unique<LatentViewCells>(config.view_cells.latent, *s.posterior);
  return s;
}

}  // namespace lslam::app
