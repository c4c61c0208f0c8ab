// A CPU ray caster for the synthetic warehouse: pinhole camera, any 6-DOF pose, flat Lambert +
// ambient shading, distance falloff, emissive ceiling lights, procedural floor tiles and box
// patterns. Deterministic; no GPU or display.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "latentslam/synth/box_bvh.h"
#include "latentslam/synth/scene.h"
#include "latentslam/util/config.h"

namespace lslam::synth {

struct CameraOptions {
  int width = 160;
  int height = 120;
  double hfov_deg = 70.0;  // horizontal field of view
  double noise_std = 2.0;  // sensor noise, in 8-bit levels (0: none)
};

template <class V>
void VisitFields(V& v, CameraOptions& o) {
  v("width", o.width, config::Between(8, 2048));
  v("height", o.height, config::Between(8, 2048));
  v("hfov_deg", o.hfov_deg, config::Between(10, 150));
  v("noise_std", o.noise_std, config::Between(0, 50));
}

// Where the camera is: position and Euler angles of the drone it is fixed to, looking along the
// drone's forward axis. yaw: counter-clockwise about z from +x; pitch: nose up; roll: right side
// down. Radians.
struct CameraPose {
  Eigen::Vector3f position;
  float yaw = 0, pitch = 0, roll = 0;
};

class Renderer {
 public:
  Renderer(const Scene& scene, const CameraOptions& camera);

  // Writes height * width * 3 bytes (RGB, row-major) and, if `depth` is given, height * width
  // metric depths along the optical axis. `noise_seed` varies the sensor noise between frames.
  void Render(const CameraPose& pose, uint64_t noise_seed, uint8_t* rgb, float* depth = nullptr) const;

  int width() const { return camera_.width; }
  int height() const { return camera_.height; }

 private:
  Eigen::Vector3f Shade(const Eigen::Vector3f& p, const Eigen::Vector3f& dir, float dist, const RayHit& hit,
                        bool hit_box, int hall_face) const;

  const Scene& scene_;
  CameraOptions camera_;
  BoxBvh bvh_;
  std::vector<float> ray_a_, ray_b_;  // per-pixel image-plane offsets (left, up) at unit depth
};

}  // namespace lslam::synth
