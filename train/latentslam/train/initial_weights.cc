#include "latentslam/train/initial_weights.h"

#include <spdlog/spdlog.h>

#include "latentslam/train/checkpoint.h"
#include "latentslam/train/export.h"
#include "latentslam/util/errors.h"

namespace lslam::train {
namespace fs = std::filesystem;

namespace {

// Throws unless the model config the source was trained with is `options`, key for key.
void CheckSameModel(const nlohmann::json& saved, const ModelOptions& options, const std::string& source) {
  if (!saved.is_object()) throw DataError(source + ": no model config to compare with this one");
  const nlohmann::json mine = config::ToJson(options);
  for (const auto& [key, value] : mine.items()) {
    const auto it = saved.find(key);
    if (it == saved.end() || *it != value) {
      throw ConfigError("train.init: " + source + " was trained with model." + key + " " +
                        (it == saved.end() ? std::string("unset") : it->dump()) + ", this config has " + value.dump() +
                        "; fine-tune with the source's model settings");
    }
  }
}

}  // namespace

void InitialiseWeights(const fs::path& source, const ModelOptions& options, StateSpaceModel& model) {
  torch::NoGradGuard no_grad;
  at::Generator generator = at::detail::getDefaultCPUGenerator();  // LoadCheckpoint sets it
  const at::Tensor rng = generator.get_state();
  if (fs::is_directory(source)) {
    const fs::path checkpoint = CheckpointPath(source);
    const auto saved = nlohmann::json::parse(ReadCheckpointConfig(checkpoint), nullptr, /*allow_exceptions=*/false);
    CheckSameModel(saved.is_object() && saved.contains("model") ? saved["model"] : nlohmann::json(), options,
                   checkpoint.string());
    const Progress p = LoadCheckpoint(checkpoint, model, nullptr);
    spdlog::info("train.init: all networks from {} (step {})", checkpoint.string(), p.step);
  } else {
    const VerifiedModel v = LoadVerifiedModel(source);
    const auto config = v.metadata.find("config");
    CheckSameModel(config != v.metadata.end() && config->is_object() && config->contains("model") ? (*config)["model"]
                                                                                                  : nlohmann::json(),
                   options, source.string());
    for (auto& [name, tensor] : PosteriorParameters(model)) {
      if (!v.module.hasattr(name)) throw DataError(source.string() + ": no parameter " + name);
      const at::Tensor saved = v.module.attr(name).toTensor();
      if (saved.sizes() != tensor.sizes()) {
        throw DataError(source.string() + ": parameter " + name +
                        " does not have the shape this model config gives it");
      }
      tensor.copy_(saved);
    }
    spdlog::info(
        "train.init: the posterior and the recurrent cell from {}; the prior's head and the likelihood "
        "start fresh",
        source.string());
  }
  generator.set_state(rng);
}

}  // namespace lslam::train
