#include "latentslam/io/trajectory_file.h"

#include <cstdio>

namespace lslam {
namespace fs = std::filesystem;

TrajectoryWriter::TrajectoryWriter(const fs::path& path) : file_(path) {
  std::fputs(
      "frame,timestamp,map_x,map_y,map_yaw,odom_x,odom_y,odom_z,odom_yaw,gt_x,gt_y,gt_z,gt_yaw,view_cell,experience\n",
      file_.get());
}

void TrajectoryWriter::Add(int64_t frame, double timestamp, const FrameResult& r,
                           const std::optional<Eigen::Vector4f>& odometry,
                           const std::optional<Eigen::Vector4f>& groundtruth) {
  std::fprintf(file_.get(), "%lld,%.6f,%.5f,%.5f,%.5f", static_cast<long long>(frame), timestamp, r.map_pose.x,
               r.map_pose.y, r.map_pose.yaw);
  for (const auto* v : {&odometry, &groundtruth}) {
    if (*v) {
      std::fprintf(file_.get(), ",%.5f,%.5f,%.5f,%.5f", (**v)[0], (**v)[1], (**v)[2], (**v)[3]);
    } else {
      std::fputs(",,,,", file_.get());
    }
  }
  std::fprintf(file_.get(), ",%d,%d\n", r.view.cell, r.experience.experience);
}

}  // namespace lslam
