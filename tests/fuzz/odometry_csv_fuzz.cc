// The odometry CSV reader (an image folder's odometry.csv) on arbitrary text; the first byte
// says how many images the folder has.
#include "fuzz_support.h"
#include "latentslam/source/odometry_csv.h"
#include "latentslam/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const size_t images = data[0];
  const std::string path = lslam::fuzz::AsFile(data + 1, size - 1, ".csv");
  try {
    lslam::ReadOdometryCsv(path, images, "images");
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
