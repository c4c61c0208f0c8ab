// The checksum of a model's weights that lslam-train stores in model.pt's metadata.json
// ("weights_checksum") and the filter verifies on load: a flipped byte in an archive's tensor
// data loads without complaint in libtorch and silently changes the descriptors.
//
// FNV-1a 64 over the parameters and buffers sorted by name; for each, its name, a zero byte,
// and its values as contiguous little-endian float32. Written as 16 lower-case hex digits.
// docs/model-format.md gives the same in Python.
#pragma once

#include <string>

namespace torch::jit {
struct Module;
}

namespace lslam::infer {

std::string WeightsChecksum(const torch::jit::Module& module);

}  // namespace lslam::infer
