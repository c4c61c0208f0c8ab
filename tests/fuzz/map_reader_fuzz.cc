// The map reader (--load-map, lslam-eval) on arbitrary text.
#include "fuzz_support.h"
#include "latentslam/io/map_file.h"
#include "latentslam/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lslam::fuzz::AsFile(data, size, ".map.json");
  try {
    lslam::ReadMapFile(path);
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  try {
    lslam::ReadMapParameters(path);
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
