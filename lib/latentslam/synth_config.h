// The config of lslam-synth: the camera and the flight's timing. The scene, route and odometry
// error model join this struct when the generator lands (issue #3).
#pragma once

#include "latentslam/config.h"

namespace lslam {

struct CameraOptions {
  int width = 160;
  int height = 120;
  double hfov_deg = 70.0;   // horizontal field of view of the pinhole camera
};

struct SynthConfig {
  unsigned long long seed = 1;
  int frames = 1000;
  double frame_rate_hz = 10.0;
  CameraOptions camera;
};

template <class V>
void Describe(V& v, CameraOptions& o) {
  v("width", o.width, config::Between(8, 4096));
  v("height", o.height, config::Between(8, 4096));
  v("hfov_deg", o.hfov_deg, config::Between(1, 179));
}

template <class V>
void Describe(V& v, SynthConfig& c) {
  v("seed", c.seed);
  v("frames", c.frames, config::AtLeast(1));
  v("frame_rate_hz", c.frame_rate_hz, config::Between(0.1, 1000));
  v("camera", c.camera);
}

}  // namespace lslam
