// The flight reader on arbitrary bytes: open, then read every frame (when they fit in 64 MB).
#include "fuzz_support.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/errors.h"

#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lslam::fuzz::AsFile(data, size, ".h5");
  try {
    const lslam::FlightReader r(path);
    if (r.size() * r.frame_bytes() <= (64u << 20)) {
      std::vector<uint8_t> frames(r.size() * r.frame_bytes());
      r.ReadFrames(0, r.size(), frames.data());
    }
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
