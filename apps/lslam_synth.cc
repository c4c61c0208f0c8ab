// lslam-synth: synthetic drone flights through a warehouse modelled on the real lab.
#include "app.h"
#include "latentslam/errors.h"
#include "latentslam/synth_config.h"

int main(int argc, char** argv) {
  CLI::App app{"Generate a synthetic warehouse flight with ground truth (HDF5, format v1).",
               "lslam-synth"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 0);
  std::string out;
  app.add_option("--out", out, "flight file to write");

  return lslam::app::Run(app, argc, argv, flags, [&] {
    const auto config = lslam::config::Load<lslam::SynthConfig>(flags.config, flags.sets);
    if (flags.check) {
      lslam::app::PrintConfig(lslam::config::ToJson(config).dump(2));
      return lslam::kExitOk;
    }
    throw std::runtime_error("flight generation is not implemented yet (issue #3); use --check");
  });
}
