// Frames into the runtime, the way a platform delivers them: FrameLoop turns one Frame (image,
// odometry or velocity, command) into one SlamRuntime step, choosing the motion source and
// keeping the previous frame's command; RunFrameLoop drives a whole FrameSource through it,
// skipping a prefix, stopping after a count and optionally pacing at the source's frame rate.
// A live callback (a ROS node, a camera loop) calls FrameLoop::Process itself.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "latentslam/slam/frame_source.h"
#include "latentslam/slam/slam_runtime.h"
#include "latentslam/slam/visual_odometry.h"

namespace lslam {

class FrameLoop {
 public:
  // `runtime` must outlive the loop.
  FrameLoop(SlamRuntime& runtime, const VisualOdometryOptions& visual_odometry);

  // One frame. The motion is the frame's absolute odometry estimate when it has one, else its
  // body-frame velocity times the time since the last processed frame, else visual odometry of
  // the image. The posterior sees the previous frame's command (a_{t-1}).
  FrameResult Process(const Frame& frame);
  // A frame not mapped (before --first-frame): only its command is kept for the next frame.
  void Skip(const Frame& frame);

 private:
  SlamRuntime& runtime_;
  VisualOdometry visual_odometry_;
  std::vector<float> prev_action_;
  double last_timestamp_ = 0;
  bool first_ = true;
};

struct FrameLoopOptions {
  int64_t first_frame = 0;  // frames before this one are skipped
  int64_t max_frames = 0;   // stop after this many mapped frames; 0: all
  bool realtime = false;    // pace at the source's nominal frame rate
  // Checked before each frame: once true, the loop stops (a safe stop on Ctrl-C). May be null.
  const std::atomic<bool>* stop = nullptr;
};

struct FrameLoopStats {
  int64_t frames = 0;    // mapped
  int64_t overruns = 0;  // with realtime: frames that took longer than their budget
  double budget_ms = 0;  // 1000 / the source's frame rate
  bool stopped = false;  // ended by `stop`, not by the source or max_frames
};

// `source` without its commands: every frame's action empty and no action names, so that a model
// gets zero commands, as from a video (lslam-run --actions none: a model trained on other
// commands than the source gives). Its label says so.
std::unique_ptr<FrameSource> WithoutCommands(std::unique_ptr<FrameSource> source);
// `source` without its odometry and velocities, so that the frame loop runs visual odometry on its
// images (lslam-run --motion visual: drift correction on a dataset whose odometry is its ground
// truth). Ground truth stays. Its label says so.
std::unique_ptr<FrameSource> WithoutMotion(std::unique_ptr<FrameSource> source);

// Maps every frame of `source`; `on_frame` sees each frame and its result.
FrameLoopStats RunFrameLoop(FrameSource& source, FrameLoop& loop, const FrameLoopOptions& options,
                            const std::function<void(const Frame&, const FrameResult&)>& on_frame);

}  // namespace lslam
