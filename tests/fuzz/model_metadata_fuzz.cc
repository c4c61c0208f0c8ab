// A model's metadata.json on arbitrary text; what it accepts must also write back as JSON.
#include "fuzz_support.h"
#include "latentslam/io/model_metadata.h"
#include "latentslam/util/errors.h"

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    const lslam::ModelMetadata m =
        lslam::ParseModelMetadata(std::string(reinterpret_cast<const char*>(data), size), "model.pt");
    (void)lslam::ToJson(m).dump();  // throws on invalid UTF-8: accepted names must be writable
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
