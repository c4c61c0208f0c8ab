// Trajectories and the map graph in the formats other tools read (docs/runtime.md, "Standard
// formats"): TUM ("timestamp tx ty tz qx qy qz qw", as evo and the TUM RGB-D benchmark tools
// read it), KITTI (one pose per line, the 3x4 [R | t] row by row, no timestamps) and g2o
// (VERTEX_SE2 per experience, EDGE_SE2 per link). Every file is written atomically.
#pragma once

#include <filesystem>
#include <vector>

#include "latentslam/slam/experience_map.h"

namespace lslam {

// A pose at a time: position (m) and heading (rad, about z); roll and pitch are zero.
struct StampedPose {
  double t = 0;
  double x = 0, y = 0, z = 0, yaw = 0;
};

void WriteTum(const std::filesystem::path& path, const std::vector<StampedPose>& poses);
void WriteKitti(const std::filesystem::path& path, const std::vector<StampedPose>& poses);

// The experience map as a pose graph: a VERTEX_SE2 (id x y theta) per experience, its index as
// the id; an EDGE_SE2 (from to dx dy dtheta, then the upper triangle of the information matrix:
// the link's least-squares weight on the diagonal, ExperienceMap::LinkWeight) per link, the
// link's odometry in the frame of `from`.
void WriteG2o(const std::filesystem::path& path, const ExperienceMap& map);

}  // namespace lslam
