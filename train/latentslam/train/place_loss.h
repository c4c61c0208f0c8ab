// A place loss on the posterior mean, beside the free energy (docs/training.md, "Place loss"):
// frames of one flight that its own dead reckoning puts at one place, seen at least gap_s apart,
// are pulled together in cosine distance (the view cells' metric), and frames it puts far apart
// are pushed to at least `margin`. No labels: the odometry the platform has anyway, through the
// runtime's own dead reckoning (slam/dead_reckoning.h, resets and jumps bridged), so a pair is
// only as right as the odometry over the time between its two frames.
#pragma once

#include <torch/torch.h>

#include <cstdint>
#include <optional>
#include <vector>

#include "latentslam/slam/motion.h"
#include "latentslam/train/train_config.h"

namespace lslam::train {

// One frame as the place loss sees it: its flight, stamp and dead-reckoned pose (none when the
// flight has no odometry: it pairs with nothing).
struct PlaceFrame {
  size_t flight = 0;
  double timestamp = 0;
  std::optional<Pose2> pose;
};

// One flight's frames: stamps, and dead-reckoned poses (empty without odometry).
struct PlaceTrack {
  size_t flight = 0;
  std::vector<double> timestamps;
  std::vector<Pose2> poses;

  PlaceFrame frame(size_t i) const;
  PlaceTrack Slice(size_t first, size_t count) const;  // frames [first, first + count)
};

// Odometry [frames, 4] (x, y, z, yaw) dead-reckoned; odometry that never changes (a video
// import's zeros) or none (nullptr) gives no poses.
PlaceTrack DeadReckonedTrack(size_t flight, const std::vector<double>& timestamps, const float* odometry,
                             size_t frames);

// Two frames are one place (same flight, within radius_m and heading_deg, at least gap_s apart)
// or apart (same flight, further than far_m), or neither: close in time, in between, or
// different flights (another flight's odometry is in another frame).
enum class PlacePair { kNone, kSame, kApart };
PlacePair Classify(const PlaceFrame& a, const PlaceFrame& b, const PlaceOptions& o);

// For each frame of a track, the frames that are one place with it (kSame), ascending: all of
// them, or kMostSamePlaceFrames spread evenly over them (a platform hovering for minutes would
// otherwise pair every frame with every other).
inline constexpr size_t kMostSamePlaceFrames = 64;
std::vector<std::vector<int32_t>> SamePlaceFrames(const PlaceTrack& track, const PlaceOptions& o);

struct PlaceLoss {
  torch::Tensor loss;       // scalar: mean distance of the kSame pairs + mean hinge of the kApart ones
  int same = 0, apart = 0;  // the pairs counted
};

// `means` [B, D], one posterior mean per frame of `frames` (every pair of them is classified).
PlaceLoss WindowPlaceLoss(const torch::Tensor& means, const std::vector<PlaceFrame>& frames, const PlaceOptions& o);

}  // namespace lslam::train
