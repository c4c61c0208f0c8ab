// A recording turned into a flight (format v1): frames from any frame source, and the
// recording's timed tracks resampled to each frame's time.
#pragma once

#include <filesystem>

#include "latentslam/import/timed_tracks.h"
#include "latentslam/slam/frame_source.h"

namespace lslam {

struct ImportSummary {
  size_t frames = 0;               // written
  size_t before = 0;               // frames skipped because they came before the odometry began
  size_t after = 0;                // ... or after it ended
  size_t resets = 0;               // odometry resets between the written frames
  double first_s = 0, last_s = 0;  // the written frames' times on the tracks' clock
};

// Writes `out` (atomically) from the frames of `frames` whose time on the tracks' clock
// (frame.timestamp + offset_s) lies within the odometry. At each frame the odometry and ground
// truth are interpolated linearly (yaw along the shorter arc), except across a reset, where the
// nearer sample is taken; the action is the latest command at or before the frame (zeros before
// the first; a recording without commands gets the one kNoCommandsAction column of zeros).
// Throws DataError naming both sources when no frame overlaps the odometry (with
// both time ranges, so that --offset can be chosen), or when a series' times do not increase.
ImportSummary ImportFlight(FrameSource& frames, const TimedTracks& tracks, double offset_s,
                           const std::filesystem::path& out, int compression_level = 4);

// Frames alone (a video, an image folder: a recording without odometry or commands): frames
// `first` ... `last` (indices, inclusive; `last` < 0: to the end) written with the odometry held
// at the origin, the one kNoCommandsAction column and no ground truth. Such a flight trains the
// free energy beside commanded flights (the place loss finds no pair in it, docs/training.md).
// Throws ConfigError when the range is empty or starts past the source's last frame.
ImportSummary ImportFrames(FrameSource& frames, int64_t first, int64_t last, const std::filesystem::path& out,
                           int compression_level = 4);

}  // namespace lslam
