// Where latent view cells get their descriptors: the onboard posterior filter (infer/) or any
// other model. Kept to this small interface so the SLAM core needs no libtorch.
#pragma once

#include <string>

#include "latentslam/slam/view_cells.h"

namespace lslam {

class DescriptorProvider {
 public:
  virtual ~DescriptorProvider() = default;
  virtual int size() const = 0;
  // The frame's descriptor: size() floats, valid until the next call. Providers may keep state
  // from frame to frame (a filter).
  virtual const float* Encode(const FrameView& frame) = 0;
  // How uncertain the last Encode's descriptor is, per dimension (size() floats; a posterior's
  // std), or nullptr when the provider does not know.
  virtual const float* uncertainty() const { return nullptr; }
  // What messages call it (the model file).
  virtual std::string name() const { return "the descriptor provider"; }
};

}  // namespace lslam
