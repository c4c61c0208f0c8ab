// A place in RatSLAM's pose-cell grid and the grid's size: what the experience map needs to know
// of the pose cells, without their dynamics or options.
#pragma once

namespace lslam {

// The grid's size in cells: dim_xy x dim_xy places, dim_th headings.
struct PoseCellGrid {
  int dim_xy = 21;
  int dim_th = 36;
};

// A place in the pose-cell grid, in cells: x, y in [0, dim_xy), th in [0, dim_th).
// Heading cell th stands for th * 2 pi / dim_th radians; heading 0 moves along +x.
struct PoseCellPosition {
  double x = 0;
  double y = 0;
  double th = 0;
};

// Wrapped Euclidean distance between two grid positions, in cells (OpenRatSLAM's delta_pc).
double PoseCellDistance(const PoseCellPosition& a, const PoseCellPosition& b, int dim_xy, int dim_th);

}  // namespace lslam
