// lslam-run: the onboard SLAM runtime. Latent (or pixel-template) view cells, pose cells and an
// experience map, built from a flight, a video, an image folder or a live camera.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/errors.h"
#include "latentslam/flight.h"
#include "latentslam/infer/torch_threads.h"
#include "latentslam/run_config.h"

int main(int argc, char** argv) {
  CLI::App app{"Build a topological map from a flight, video or camera with learned view cells.",
               "lslam-run"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);  // onboard: one inference thread by default
  std::string model, flight_path, out, view_cells;
  app.add_option("--model", model, "exported posterior (TorchScript model.pt)")->check(CLI::ExistingFile);
  app.add_option("--flight", flight_path, "flight file (HDF5, format v1)")->check(CLI::ExistingFile);
  app.add_option("--out", out, "output folder: map.json, trajectory.csv, frames.jsonl, map.png");
  app.add_option("--view-cells", view_cells, "view-cell kind (overrides view_cells.kind)")
      ->check(CLI::IsMember({"latent", "template"}));

  return lslam::app::Run(app, argc, argv, flags, [&] {
    std::vector<std::string> sets = flags.sets;
    if (!view_cells.empty()) sets.push_back("view_cells.kind=" + view_cells);
    const auto config = lslam::config::Load<lslam::RunConfig>(flags.config, sets);
    if (!flight_path.empty()) spdlog::info("{}", lslam::Summarize(lslam::FlightReader(flight_path)));
    spdlog::info("libtorch intra-op threads: {}", lslam::infer::SetTorchThreads(flags.threads));
    if (flags.check) {
      lslam::app::PrintConfig(lslam::config::ToJson(config).dump(2));
      return lslam::kExitOk;
    }
    throw std::runtime_error("mapping is not implemented yet (issue #5); use --check");
  });
}
