// The odometry CSV that goes with an image folder (lslam-run --images DIR --odometry CSV): a
// header row naming the columns, then one row per image (see image_folder_source.h).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

namespace lslam {

struct CsvOdometry {
  bool velocity = false;            // rows are vx, vy, 0, vyaw (body frame) rather than poses
  std::vector<Eigen::Vector4f> poses;
  std::vector<double> timestamps;   // empty without a timestamp column
};

// Reads `csv` for `images` images of folder `dir`; DataError naming the file, line and column.
CsvOdometry ReadOdometryCsv(const std::string& csv, size_t images, const std::string& dir);

}  // namespace lslam
