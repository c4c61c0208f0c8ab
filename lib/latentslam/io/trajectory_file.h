// trajectory.csv, lslam-run's per-frame poses (docs/runtime.md): frame, timestamp, the map pose,
// the raw odometry and the ground truth (empty where unknown), the view cell and experience.
// Rows stream to a temporary file that Commit() renames into place.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>

#include <Eigen/Core>

#include "latentslam/slam/slam_runtime.h"
#include "latentslam/util/atomic_file.h"

namespace lslam {

class TrajectoryWriter {
 public:
  // Writes the header row. Without Commit() the temporary file is removed.
  explicit TrajectoryWriter(const std::filesystem::path& path);

  // `odometry` and `groundtruth` are x, y, z, yaw.
  void Add(int64_t frame, double timestamp, const FrameResult& result, const std::optional<Eigen::Vector4f>& odometry,
           const std::optional<Eigen::Vector4f>& groundtruth);
  void Commit() { file_.Commit(); }

 private:
  StreamedFile file_;
};

}  // namespace lslam
