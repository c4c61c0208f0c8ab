// A flight's frames as the model sees them (resized by area averaging, normalised): either all
// held in memory, or read from the flight's file a window at a time (`data.stream`), so that
// training data larger than memory can be used. Both give the same tensors, bit for bit.
#pragma once

#include <torch/torch.h>

#include <memory>

#include "latentslam/train/train_config.h"

namespace lslam {
class FlightReader;
}

namespace lslam::train {

// The trainer's preprocessing of a batch of raw frames [B, H, W, 3] uint8 -> [B, 3, S, S] float,
// the same as the exported model's (io/model_metadata.h).
torch::Tensor PreprocessFrames(const torch::Tensor& rgb_bhwc, const ModelOptions& model);

class FrameStore {
 public:
  FrameStore() = default;
  explicit FrameStore(torch::Tensor images);  // in memory: [N, 3, S, S]
  // Every frame of `flight` read and preprocessed now, into memory.
  static FrameStore Load(const FlightReader& flight, const ModelOptions& model);
  // Nothing read now: each Window() reads its frames from `flight`.
  static FrameStore Stream(std::shared_ptr<const FlightReader> flight, const ModelOptions& model);

  int64_t size() const { return size_; }
  bool streamed() const { return reader_ != nullptr; }
  // Frames [first, first + count) as [count, 3, S, S]: a view of the memory, or freshly read.
  // Throws std::out_of_range outside [0, size()).
  torch::Tensor Window(int64_t first, int64_t count) const;
  // Frames [first, first + count) as a store of their own (nothing is copied or read).
  FrameStore Slice(int64_t first, int64_t count) const;

 private:
  torch::Tensor images_;                        // in memory (undefined when streamed)
  std::shared_ptr<const FlightReader> reader_;  // streamed
  ModelOptions model_;
  int64_t first_ = 0, size_ = 0;  // streamed: the flight's frames [first_, first_ + size_)
};

}  // namespace lslam::train
