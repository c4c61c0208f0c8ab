#include "latentslam/infer/weights_checksum.h"

#include <torch/script.h>

#include <map>

#include "latentslam/io/model_metadata.h"
#include "latentslam/util/checksum.h"
#include "latentslam/util/errors.h"

namespace lslam::infer {
namespace {

Fnv1a64 HashWeights(const torch::jit::Module& module) {
  std::map<std::string, torch::Tensor> named;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) named[p.name] = p.value;
  for (const auto& b : module.named_buffers(/*recurse=*/true)) named[b.name] = b.value;
  Fnv1a64 h;
  for (const auto& [name, tensor] : named) {
    h.Add(name.data(), name.size() + 1);  // with its '\0'
    const torch::Tensor t = tensor.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    h.Add(t.data_ptr(), size_t(t.numel()) * sizeof(float));
  }
  return h;
}

}  // namespace

std::string WeightsOnlyChecksum(const torch::jit::Module& module) { return HashWeights(module).hex(); }

std::string ModelChecksum(const torch::jit::Module& module, const nlohmann::json& metadata) {
  const std::string text = CanonicalMetadataText(metadata);
  return HashWeights(module).Add(text.data(), text.size()).hex();
}

void VerifyModelChecksum(const torch::jit::Module& module, const nlohmann::json& metadata, const std::string& file) {
  const auto stated = metadata.is_object() ? metadata.find("weights_checksum") : metadata.end();
  const std::string said = stated != metadata.end() && stated->is_string() ? stated->get<std::string>() : "nothing";
  const std::string checksum = ModelChecksum(module, metadata);
  if (checksum != said && said == WeightsOnlyChecksum(module)) {  // intact, from before the metadata was covered
    throw DataError(file +
                    ": its checksum covers the weights only (exported before the checksum covered "
                    "metadata.json): stamp it again with lslam-train export --checkpoint " +
                    file + " --out NEW.pt");
  }
  if (checksum != said) {
    throw DataError(file + ": the weights' checksum is " + checksum + " but metadata.json says " + said +
                    " (it covers the weights and metadata.json): the file is damaged (copy or export it again)");
  }
}

}  // namespace lslam::infer
