// What a view-cell module (latent or template) reports for one frame.
#pragma once

#include <limits>

namespace lslam {

struct ViewCellMatch {
  int cell = -1;          // the frame's view cell (new or matched); ids are dense from 0
  bool created = false;   // `cell` was made for this frame
  // The nearest cell that existed before this frame and its distance, also when a new cell
  // was made (-1 and infinity when there was none).
  int best_cell = -1;
  double best_distance = std::numeric_limits<double>::infinity();
};

}  // namespace lslam
