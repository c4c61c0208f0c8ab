// The config parser on arbitrary text, as each app's config file: lslam-run's, lslam-synth's and
// lslam-eval's structs, with their ranges and cross-field checks.
#include "fuzz_support.h"
#include "latentslam/eval/eval_options.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/synth/synth_config.h"
#include "latentslam/util/errors.h"

template <class T>
void Parse(const std::string& path) {
  try {
    lslam::config::Load<T>(path);
  } catch (const lslam::ConfigError& e) {
    lslam::fuzz::CheckMessage(e);
  }
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = lslam::fuzz::AsFile(data, size, ".json");
  Parse<lslam::SlamConfig>(path);
  Parse<lslam::synth::SynthConfig>(path);
  Parse<lslam::EvalOptions>(path);
  return 0;
}
