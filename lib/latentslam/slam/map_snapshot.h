// Everything a map holds, as plain data: the view cells with their descriptors and where each
// sits in the pose cells, the experiences and the links. SlamRuntime takes one out (Snapshot) and
// continues from one (Restore); io/map_file.h reads and writes it as map.json.
#pragma once

#include <string>
#include <vector>

#include "latentslam/slam/experience_map.h"
#include "latentslam/slam/pose_cell_position.h"
#include "latentslam/slam/view_cell_kind.h"

namespace lslam {

struct MapSnapshot {
  std::string source;  // where it came from (a file name), for messages; may be empty
  ViewCellKind kind = ViewCellKind::kLatent;
  int descriptor_size = 0;
  std::vector<float> descriptors;                 // view_cells() x descriptor_size
  std::vector<PoseCellPosition> view_cell_poses;  // where each view cell sits in the pose cells
  std::vector<Experience> experiences;
  std::vector<ExperienceLink> links;
  int view_cells() const { return static_cast<int>(view_cell_poses.size()); }
};

}  // namespace lslam
