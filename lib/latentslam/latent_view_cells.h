// Latent view cells, the method's replacement for RatSLAM's pixel templates: a frame's
// descriptor (the posterior mean) is compared by cosine distance 1 - cos(a, b) with every stored
// cell; when the nearest is farther than latent_threshold a new cell stores the descriptor.
// Cells live in one contiguous row-major matrix of unit vectors, so matching is one
// matrix-vector product (4 * dim bytes per cell).
#pragma once

#include <vector>

#include "latentslam/descriptor_provider.h"
#include "latentslam/run_config.h"
#include "latentslam/view_cells.h"

namespace lslam {

class LatentViewCells : public ViewCells {
 public:
  // `provider` must outlive the cells.
  LatentViewCells(const ViewCellOptions& options, DescriptorProvider& provider);

  ViewCellMatch Observe(const FrameView& frame) override;
  // The same for a descriptor computed elsewhere (`descriptor_size()` floats).
  ViewCellMatch ObserveDescriptor(const float* descriptor);

  int size() const override { return count_; }
  int descriptor_size() const override { return dim_; }
  const float* descriptor(int id) const override { return cells_.data() + size_t(id) * size_t(dim_); }
  void Restore(const float* descriptor) override;

  // Pre-allocates room for `cells` cells.
  void Reserve(int cells);

 private:
  ViewCellOptions options_;
  DescriptorProvider& provider_;
  int dim_;
  int count_ = 0;
  std::vector<float> cells_;      // count_ x dim_, unit rows
  std::vector<float> query_;      // dim_
  std::vector<float> scores_;     // count_
};

}  // namespace lslam
