// Reading a saved map (lslam-run's map.json, written by MapOutput) to continue from it
// (--load-map): its view cells with descriptors and pose-cell positions, experiences and links.
#pragma once

#include <string>
#include <vector>

#include "latentslam/experience_map.h"
#include "latentslam/pose_cells.h"

namespace lslam {

struct SavedMap {
  std::string path;
  std::string kind;             // latent | template
  int descriptor_size = 0;
  std::vector<float> descriptors;                // cells x descriptor_size
  std::vector<PoseCellPosition> view_cell_poses; // where each view cell sits in the pose cells
  std::vector<Experience> experiences;
  std::vector<ExperienceLink> links;
  int view_cells() const { return static_cast<int>(view_cell_poses.size()); }
};

// Throws DataError "<file>: <field>: <problem>" when the file is not a map of this format.
SavedMap ReadMapFile(const std::string& path);

}  // namespace lslam
