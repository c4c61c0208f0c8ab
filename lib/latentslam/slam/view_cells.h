// What a view-cell module (latent or template) reports for one frame.
#pragma once

#include <cstdint>

#include <limits>

namespace lslam {

struct ViewCellMatch {
  int cell = -1;         // the frame's view cell (new or matched); ids are dense from 0
  bool created = false;  // `cell` was made for this frame
  // The nearest cell that existed before this frame and its distance, also when a new cell
  // was made (-1 and infinity when there was none).
  int best_cell = -1;
  double best_distance = std::numeric_limits<double>::infinity();
};

// One frame as the view cells see it: RGB, 8 bits per channel, rows of width * 3 bytes, and the
// command that led to it (a_{t-1}; may be empty).
struct FrameView {
  const std::uint8_t* rgb = nullptr;
  int width = 0;
  int height = 0;
  const float* prev_action = nullptr;
  int action_size = 0;
};

// The local view cells, either kind (latent descriptors or pixel templates).
class ViewCells {
 public:
  virtual ~ViewCells() = default;
  virtual ViewCellMatch Observe(const FrameView& frame) = 0;
  virtual int size() const = 0;
  // Every cell's stored descriptor (for the map file): descriptor_size() floats.
  virtual int descriptor_size() const = 0;
  virtual const float* descriptor(int id) const = 0;
  // Appends a cell with a stored descriptor (--load-map).
  virtual void Restore(const float* descriptor) = 0;
};

}  // namespace lslam
