// The config of lslam-synth: camera, scene layout, route, odometry error model and timing.
// Presets are JSON files configs/synth/<name>.json; the defaults of every struct describe the
// real lab, so a preset only names its route and what else differs.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "latentslam/synth/camera_effects.h"
#include "latentslam/synth/flight_model.h"
#include "latentslam/synth/odometry_model.h"
#include "latentslam/synth/renderer.h"
#include "latentslam/synth/scene.h"
#include "latentslam/util/config.h"

namespace lslam::synth {

struct SynthConfig {
  unsigned long long seed = 1;        // the flight: height profile, sensor and odometry noise
  unsigned long long scene_seed = 7;  // the lab's contents; shared but by the re-stocked presets
  int frames = 1000;
  double frame_rate_hz = 10.0;
  int compression_level = 4;
  CameraOptions camera;
  CameraEffectsOptions camera_effects;  // domain randomisation, off by default
  LayoutOptions scene;
  RouteOptions route;
  OdometryModelOptions odometry;
};

template <class V>
void VisitFields(V& v, SynthConfig& c) {
  v("seed", c.seed, config::Between(0, config::kMaxSeed));
  v("scene_seed", c.scene_seed, config::Between(0, config::kMaxSeed));
  v("frames", c.frames, config::Between(1, 10000000));
  v("frame_rate_hz", c.frame_rate_hz, config::Between(0.5, 200));
  v("compression_level", c.compression_level, config::Between(0, 9));
  v("camera", c.camera);
  v("camera_effects", c.camera_effects);
  v("scene", c.scene);
  v("route", c.route);
  v("odometry", c.odometry);
}

// The most waypoints a route may have (the presets have at most 8).
inline constexpr size_t kMaxWaypoints = 1000;

// Checks the route against the scene built from the config (the layout itself was checked by
// config::Parse, scene.h's CheckFields): two to kMaxWaypoints [x, y] waypoints, inside the hall,
// heights below the ceiling, no leg through a rack or an object, and the camera effects' ranges.
// Throws ConfigError naming `origin` and the key path.
void CheckSynthConfig(const SynthConfig& c, const Scene& scene, const std::string& origin);

// The folder holding the preset files: $LSLAM_SYNTH_PRESETS, else the installed
// share/latentslam/configs/synth beside the executable, else the source tree's configs/synth.
std::filesystem::path PresetDir();
std::vector<std::string> PresetNames();
// The preset's file; throws ConfigError listing the known presets when there is none.
std::filesystem::path PresetPath(const std::string& name);

}  // namespace lslam::synth
