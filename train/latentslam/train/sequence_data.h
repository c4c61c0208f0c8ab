// Training data: every flight's frames resized and normalised (in memory, or read per window:
// frame_store.h), and batches of random windows of L consecutive steps drawn from them.
#pragma once

#include <torch/torch.h>

#include <string>
#include <vector>

#include "latentslam/train/frame_store.h"
#include "latentslam/train/place_loss.h"
#include "latentslam/train/train_config.h"

namespace lslam::train {

// One flight, ready for training.
struct FlightFrames {
  std::string path;
  FrameStore frames;           // N frames [3, S, S] float, normalised
  torch::Tensor prev_actions;  // [N, A]: row t holds a_{t-1}, row 0 zeros
  PlaceTrack place;            // stamps and dead-reckoned poses, for the place loss
};

// Reads a flight (validated by FlightReader) and, unless `stream`, resizes every frame to S x S
// by area averaging (the same as the exported model's preprocessing) and normalises it into
// memory; streamed, each window is read and preprocessed when a batch needs it. Throws DataError
// when the flight's action count differs from the model's. `index` numbers the flight for the
// place loss (flights are paired only with themselves).
FlightFrames LoadFlightFrames(const std::string& path, const ModelOptions& model, size_t index = 0,
                              bool stream = false);

struct Batch {
  torch::Tensor frames;          // [B, L, 3, S, S]
  torch::Tensor prev_actions;    // [B, L, A]
  std::vector<PlaceFrame> ends;  // each window's last frame, for the place loss
};

// Windows of `length` steps over a set of flights. An epoch covers every flight once, cut into
// windows at a random offset and shuffled; the plan depends only on (seed, epoch), so a resumed
// run sees the same batches.
class WindowSampler {
 public:
  WindowSampler(const std::vector<FlightFrames>& flights, int length, int batch_size, uint64_t seed);

  // For the place loss: every odd window of a batch becomes a partner of the window before it,
  // ending at a frame that is one place with that window's last frame (place_loss.h), where the
  // flight has one; otherwise it stays the plan's. Windows 2k and 2k+1 of a batch are a pair, so a
  // rank's shard keeps its pairs when it starts at an even window.
  void PairPlaces(const PlaceOptions& options);

  void StartEpoch(int epoch);
  size_t batches() const;  // in the current epoch (the last partial batch is dropped)
  // Batch `index` of the epoch, or its windows [first, first + count) only (a rank's shard;
  // first + count <= batch size). The number of windows varies by up to one per flight with the
  // epoch's random offset, while the trainer runs every epoch with the first one's number of
  // batches: an index past this epoch's windows takes them from its start again (never a read
  // past the plan, which crashed).
  Batch Get(size_t index) const;
  Batch Get(size_t index, size_t first, size_t count) const;
  // A fixed set of at most `max_windows` windows (offset 0, in order), for validation.
  std::vector<Batch> FixedBatches(int max_windows) const;
  size_t windows() const { return plan_.size(); }

 private:
  Batch Assemble(const std::vector<std::pair<size_t, int64_t>>& windows) const;

  const std::vector<FlightFrames>& flights_;
  int length_, batch_size_;
  uint64_t seed_;
  int epoch_ = 0;
  std::vector<std::pair<size_t, int64_t>> plan_;               // (flight, first frame)
  std::vector<std::vector<std::vector<int32_t>>> same_place_;  // per flight, per frame (PairPlaces)
};

}  // namespace lslam::train
