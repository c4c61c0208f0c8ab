// lslam-eval: loop-closure precision/recall and map error of lslam-run outputs vs ground truth.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/errors.h"
#include "latentslam/eval_config.h"
#include "latentslam/flight.h"

int main(int argc, char** argv) {
  CLI::App app{"Evaluate lslam-run outputs against a flight's ground truth.", "lslam-eval"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 0);
  std::vector<std::string> runs;
  std::string flight_path, out;
  app.add_option("--run", runs, "lslam-run output folders (several: side-by-side report)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--flight", flight_path, "the flight the runs mapped (with ground truth)")
      ->check(CLI::ExistingFile);
  app.add_option("--out", out, "report folder: report.json, report.md, PNGs");

  return lslam::app::Run(app, argc, argv, flags, [&] {
    const auto config = lslam::config::Load<lslam::EvalConfig>(flags.config, flags.sets);
    if (!flight_path.empty()) {
      const lslam::FlightReader flight(flight_path);
      if (!flight.tracks().has_groundtruth()) {
        throw lslam::DataError(flight_path + ": /groundtruth/pose: missing; evaluation needs it");
      }
      spdlog::info("{}", lslam::Summarize(flight));
    }
    if (flags.check) {
      lslam::app::PrintConfig(lslam::config::ToJson(config).dump(2));
      return lslam::kExitOk;
    }
    throw std::runtime_error("evaluation is not implemented yet (issue #6); use --check");
  });
}
