// The ULog reader (lslam-import px4) on arbitrary bytes, then every topic read and the PX4
// tracks built from what it accepted.
#include "fuzz_support.h"
#include "latentslam/import/px4_log.h"
#include "latentslam/import/ulog.h"
#include "latentslam/util/errors.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lslam::fuzz::AsFile(data, size, ".ulg");
  try {
    const lslam::ULogFile log(path);
    for (const auto& topic : log.topics()) log.Read(topic, {});
    lslam::ReadPx4Tracks(log);
  } catch (const lslam::DataError& e) {
    lslam::fuzz::CheckMessage(e);
  }
  return 0;
}
