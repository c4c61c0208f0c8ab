// Pictures of a synthetic flight for people: a contact sheet of sampled frames and a top-down
// plan of the lab with the ground-truth route and the odometry drawn over it.
#pragma once

#include <cstdint>
#include <filesystem>
#include <vector>

#include <Eigen/Core>

#include "latentslam/synth/scene.h"

namespace lslam::synth {

struct SampledFrame {
  int index = 0;
  std::vector<uint8_t> rgb;  // height * width * 3
};

// Writes a grid of frames (4 per row), each labelled with its index, as a PNG (atomically).
void WriteContactSheet(const std::filesystem::path& png, const std::vector<SampledFrame>& frames, int width,
                       int height);

// Writes the lab plan with the ground-truth track (green) and the odometry (red, drawn from the
// take-off point, which is the odometry's origin; its resets show as jumps back there).
void WritePlan(const std::filesystem::path& png, const Scene& scene, const std::vector<Eigen::Vector2f>& groundtruth,
               const std::vector<Eigen::Vector2f>& odometry);

}  // namespace lslam::synth
