// TUM RGB-D sequences (Sturm et al., "A benchmark for the evaluation of RGB-D SLAM systems",
// IROS 2012): rgb.txt ("timestamp filename" per line, '#' comments) and groundtruth.txt
// ("timestamp tx ty tz qx qy qz qw"), times in seconds. The quaternion turns the colour camera's
// optical frame (x right, y down, z forward) into the motion-capture world, whose z is up.
#pragma once

#include <filesystem>

#include "latentslam/import/timed_tracks.h"

namespace lslam {

// `root` holds rgb.txt and groundtruth.txt. Times are seconds since the first image; the
// sequences have no odometry: the ground truth stands in for it. Its attitude is
// CameraAttitudeOf's (yaw: the optical axis's heading). Throws DataError naming the file, the
// line and the problem.
DatasetRecording ReadTumRgbdDataset(const std::filesystem::path& root);

}  // namespace lslam
