// Latent view cells, the method's replacement for RatSLAM's pixel templates: a frame's
// descriptor (the posterior mean) is compared by cosine distance 1 - cos(a, b) with every stored
// cell; when the nearest is farther than the threshold a new cell stores the descriptor.
// Cells live in one contiguous row-major matrix of unit vectors, so matching is one
// matrix-vector product (4 * dim bytes per cell).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "latentslam/slam/cell_index.h"
#include "latentslam/slam/descriptor_provider.h"
#include "latentslam/slam/view_cells.h"

namespace lslam {

struct LatentViewCellOptions {
  // A frame matches a cell when the cosine distance 1 - cos(descriptor, cell) is at most this.
  // Chosen for the shipped model by tools/experiments/tune.sh on the tuning flights
  // (docs/RESULTS.md), together with max_uncertainty and the experience map's odometry gate.
  double threshold = 0.04;
  // A frame whose descriptor is this uncertain (the mean of the posterior's std over the
  // dimensions) is no view: it neither matches nor makes a cell (ViewCellMatch::cell -1), so it
  // injects no pose-cell energy and closes no loop. A blank wall is such a frame: the posterior
  // learns little from it, and every blank wall looks alike (docs/RESULTS.md). The first frame
  // of a run is always a view: the map starts there. 0: off.
  double max_uncertainty = 0.125;
  // How the nearest cell is found: exact by default.
  CellSearchOptions index;
};

class LatentViewCells : public ViewCells {
 public:
  // `provider` must outlive the cells.
  LatentViewCells(const LatentViewCellOptions& options, DescriptorProvider& provider);

  ViewCellMatch Observe(const FrameView& frame) override;
  // The same for a descriptor computed elsewhere (`descriptor_size()` floats).
  ViewCellMatch ObserveDescriptor(const float* descriptor);

  int size() const override { return cells_.size(); }
  int descriptor_size() const override { return dim_; }
  const float* descriptor(int id) const override { return cells_.row(id); }
  void Restore(const float* descriptor) override;

  // Pre-allocates room for `cells` cells.
  void Reserve(int cells);

 private:
  LatentViewCellOptions options_;
  DescriptorProvider& provider_;
  int dim_;
  int64_t observed_ = 0;      // descriptors seen, for messages
  bool viewed_ = false;       // a frame of this run has been a view
  CellIndex cells_;           // unit rows
  std::vector<float> query_;  // dim_
};

}  // namespace lslam
