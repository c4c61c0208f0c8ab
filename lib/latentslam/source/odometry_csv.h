// The odometry CSV that goes with an image folder (lslam-run --images DIR --odometry CSV): a
// header row naming the columns, then one row per image (see image_folder_source.h).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace lslam {

struct CsvOdometry {
  bool velocity = false;  // rows are vx, vy, 0, vyaw (body frame) rather than poses
  std::vector<Eigen::Vector4f> poses;
  std::vector<double> timestamps;  // empty without a timestamp column
};

// The bounds of each column's values (a drone's, with room to spare). They keep every value a
// float holds to a few millimetres or milliradians, so that no pose becomes NaN or Inf downstream.
inline constexpr double kMaxCsvPosition = 1e5;  // x, y, z: m (float steps of 8 mm there)
inline constexpr double kMaxCsvYaw = 1e4;       // yaw: rad, unwrapped (1 mrad steps there)
inline constexpr double kMaxCsvSpeed = 100;     // vx, vy: m/s
inline constexpr double kMaxCsvTurnRate = 100;  // vyaw: rad/s
inline constexpr double kMaxCsvTime = 1e11;     // timestamp, time: s (not ms or ns)
inline constexpr double kMaxCsvFrame = 1e15;    // frame: a number a double holds exactly

// Reads `csv` for `images` images of folder `dir`; DataError naming the file, line and column
// (a value that is not a number, or outside its column's bounds above).
CsvOdometry ReadOdometryCsv(const std::string& csv, size_t images, const std::string& dir);

}  // namespace lslam
