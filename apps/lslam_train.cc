// lslam-train: learns the generative model (prior, posterior, likelihood) from flights and
// exports the posterior as TorchScript.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/errors.h"
#include "latentslam/flight.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/train/train_config.h"

int main(int argc, char** argv) {
  CLI::App app{"Train the latent state-space model on recorded flights; export TorchScript.",
               "lslam-train"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 0);
  std::vector<std::string> data;
  std::string out, resume;
  app.add_option("--data", data, "flight files (HDF5, format v1)")->required()->check(CLI::ExistingFile);
  app.add_option("--out", out, "run folder: config.json, metrics.jsonl, checkpoints/, model.pt");
  app.add_option("--resume", resume, "continue the run in this folder from its last checkpoint");

  return lslam::app::Run(app, argc, argv, flags, [&] {
    const auto config = lslam::train::LoadTrainConfig(flags.config, flags.sets);
    for (const auto& path : data) {
      const lslam::FlightReader flight(path);
      spdlog::info("{}", lslam::Summarize(flight));
      const auto columns = flight.tracks().actions.cols();
      if (columns != config.model.action_size) {
        throw lslam::DataError(path + ": /action: has " + std::to_string(columns) +
                               " columns but model.action_size is " +
                               std::to_string(config.model.action_size));
      }
    }
    spdlog::info("libtorch intra-op threads: {}", lslam::infer::SetTorchThreads(flags.threads));
    if (flags.check) {
      lslam::app::PrintConfig(lslam::config::ToJson(config).dump(2));
      return lslam::kExitOk;
    }
    if (out.empty() && resume.empty()) throw lslam::ConfigError("--out: required (or --resume)");
    throw std::runtime_error("training is not implemented yet (issue #4); use --check");
  });
}
