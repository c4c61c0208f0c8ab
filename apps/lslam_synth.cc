// lslam-synth: synthetic drone flights through a warehouse modelled on the real lab.
#include <spdlog/spdlog.h>

#include "app.h"
#include "latentslam/synth/flight_generator.h"
#include "latentslam/synth/scene.h"
#include "latentslam/synth/synth_config.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/progress.h"

int main(int argc, char** argv) {
  CLI::App app{"Generate a synthetic warehouse flight with ground truth (HDF5, format v1).", "lslam-synth"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 1);
  std::string preset, out, preview;
  long long seed = -1;
  std::string names;  // every preset there is, for the help
  for (const auto& n : lslam::synth::PresetNames()) names += (names.empty() ? "" : ", ") + n;
  auto* preset_opt = app.add_option("--preset", preset, "named preset (configs/synth/NAME.json): " + names);
  app.add_option("--seed", seed, "flight seed (overrides the preset's seed)")
      ->check(CLI::Range(0LL, static_cast<long long>(lslam::config::kMaxSeed)));
  app.add_option("--out", out, "flight file to write (HDF5)");
  app.add_option("--preview", preview, "also write contact_sheet.png and route.png here");
  preset_opt->excludes(app.get_option("--config"));

  return lslam::app::Main(app, argc, argv, flags, [&] {
    using namespace lslam::synth;
    const std::string file = preset.empty() ? flags.config : PresetPath(preset).string();
    std::vector<std::string> sets = flags.sets;
    if (seed >= 0) sets.push_back("seed=" + std::to_string(seed));
    lslam::config::Document doc;
    const auto config = lslam::config::Load<SynthConfig>(file, sets, &doc);
    const Scene scene = BuildScene(config.scene, config.scene_seed);
    CheckSynthConfig(config, scene, doc.origin.Where("route"));
    if (lslam::app::CheckOnly(flags, config)) return lslam::kExitOk;
    if (out.empty()) throw lslam::ConfigError("--out: required (the flight file to write)");
    spdlog::info("scene: {} boxes, {} lights; flying {} frames at {}x{}", scene.boxes.size(), scene.lights.size(),
                 config.frames, config.camera.width, config.camera.height);
    lslam::ProgressLine progress("frames", config.frames);
    const FlightStats s = GenerateFlight(config, scene, out, preview, [&](int n) { progress.Update(n); });
    progress.Finish();
    spdlog::info(
        "{}: {} frames, {:.1f} m flown, {} waypoints, {} odometry resets; {:.1f} s "
        "({:.0f} frames/s rendering)",
        out, s.frames, s.distance_m, s.waypoints_reached, s.resets, s.total_seconds,
        s.frames / std::max(1e-9, s.render_seconds));
    if (!preview.empty()) spdlog::info("preview: {}/contact_sheet.png, {}/route.png", preview, preview);
    return lslam::kExitOk;
  });
}
