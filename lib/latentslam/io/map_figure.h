// map.png, the figure lslam-run writes beside the map: the ground truth, the raw odometry and the
// experience map in three panels side by side (like the drone paper's Figure 2), with the loop
// closures and the odometry resets marked.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace lslam {

struct MapFigure {
  std::string note;                          // the line under the title (counts)
  std::vector<Eigen::Vector2d> truth, raw;   // per frame: ground truth, raw odometry (either may be empty)
  std::vector<Eigen::Vector2d> experiences;  // the map's nodes, aligned to the ground truth when `aligned`
  bool aligned = false;
  std::vector<std::pair<int, int>> links;         // between experiences
  std::vector<int> experience_of_frame;           // per frame
  std::vector<size_t> loop_frames, reset_frames;  // frames that closed a loop / reset the odometry
};

// Draws `figure` into `png` (util/plot.h); throws like plot::Figure::Save.
void WriteMapFigure(const MapFigure& figure, const std::filesystem::path& png);

}  // namespace lslam
