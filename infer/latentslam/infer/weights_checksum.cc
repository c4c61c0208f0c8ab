#include "latentslam/infer/weights_checksum.h"

#include <torch/script.h>

#include <map>

#include "latentslam/util/checksum.h"

namespace lslam::infer {

std::string WeightsChecksum(const torch::jit::Module& module) {
  std::map<std::string, torch::Tensor> named;
  for (const auto& p : module.named_parameters(/*recurse=*/true)) named[p.name] = p.value;
  for (const auto& b : module.named_buffers(/*recurse=*/true)) named[b.name] = b.value;
  Fnv1a64 h;
  for (const auto& [name, tensor] : named) {
    h.Add(name.data(), name.size() + 1);  // with its '\0'
    const torch::Tensor t = tensor.detach().to(torch::kCPU, torch::kFloat32).contiguous();
    h.Add(t.data_ptr(), size_t(t.numel()) * sizeof(float));
  }
  return h.hex();
}

}  // namespace lslam::infer
