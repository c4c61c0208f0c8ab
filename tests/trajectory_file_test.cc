#include "latentslam/io/trajectory_file.h"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "flight_fixtures.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

TEST(TrajectoryFileTest, OneRowPerFrameWithEmptyUnknowns) {
  const fs::path p = testing::TestDir("trajectory") / "trajectory.csv";
  FrameResult r;
  r.map_pose = {1.5, -2.25, 0.5};
  r.view.cell = 4;
  r.experience.experience = 7;
  {
    TrajectoryWriter w(p);
    w.Add(3, 0.3, r, Eigen::Vector4f(1, 2, 3, 0.25f), std::nullopt);
    w.Commit();
  }
  std::ifstream in(p);
  std::string header, row, extra;
  std::getline(in, header);
  std::getline(in, row);
  EXPECT_FALSE(std::getline(in, extra));
  EXPECT_EQ(
      header,
      "frame,timestamp,map_x,map_y,map_yaw,odom_x,odom_y,odom_z,odom_yaw,gt_x,gt_y,gt_z,gt_yaw,view_cell,experience");
  EXPECT_EQ(row, "3,0.300000,1.50000,-2.25000,0.50000,1.00000,2.00000,3.00000,0.25000,,,,,4,7");
}

TEST(TrajectoryFileTest, AnUncommittedFileLeavesNothing) {
  const fs::path dir = testing::TestDir("trajectory-abandon");
  { TrajectoryWriter w(dir / "trajectory.csv"); }
  EXPECT_TRUE(fs::is_empty(dir));
}

}  // namespace
}  // namespace lslam
