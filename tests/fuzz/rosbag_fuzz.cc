// The ROS 1 bag reader (lslam-import bag) on arbitrary bytes: the index, then every message
// record through the chunks (plain, bz2 or lz4).
#include "fuzz_support.h"
#include "latentslam/import/rosbag_file.h"
#include "latentslam/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lslam::fuzz::AsFile(data, size, ".bag");
  try {
    const lslam::RosBagFile bag(path);
    lslam::RosBagFile::Cursor cursor(bag);
    uint32_t connection = 0;
    uint64_t time_ns = 0;
    const uint8_t* message = nullptr;
    size_t bytes = 0;
    while (cursor.Next(connection, time_ns, message, bytes)) {}
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
