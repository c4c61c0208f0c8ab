// Flies a route through the scene and writes the flight: rendered frames, commands, odometry
// and exact ground truth, in flight format v1.
#pragma once

#include <filesystem>
#include <functional>

#include "latentslam/synth/scene.h"
#include "latentslam/synth/synth_config.h"

namespace lslam::synth {

struct FlightStats {
  int frames = 0;
  int resets = 0;  // odometry tracking-loss events
  int waypoints_reached = 0;
  double distance_m = 0;      // flown, ground truth
  double render_seconds = 0;  // wall time spent rendering
  double total_seconds = 0;
};

// Writes `out` atomically. With a non-empty `preview_dir`, also writes contact_sheet.png and
// route.png there. `config` must have passed CheckSynthConfig for `scene`. `on_frame`, when set,
// hears the number of frames written after each one (a progress line).
FlightStats GenerateFlight(const SynthConfig& config, const Scene& scene, const std::filesystem::path& out,
                           const std::filesystem::path& preview_dir = {},
                           const std::function<void(int frames_done)>& on_frame = {});

}  // namespace lslam::synth
