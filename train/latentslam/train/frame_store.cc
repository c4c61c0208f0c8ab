#include "latentslam/train/frame_store.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "latentslam/io/flight.h"

namespace lslam::train {

torch::Tensor PreprocessFrames(const torch::Tensor& rgb_bhwc, const ModelOptions& m) {
  const auto x = rgb_bhwc.permute({0, 3, 1, 2}).to(torch::kFloat32).div(255.0);
  const auto resized = torch::adaptive_avg_pool2d(x, {m.image_size, m.image_size});
  return resized.sub(m.pixel_mean).div(m.pixel_std).contiguous();
}

namespace {

// Frames [first, first + count) of `flight`, preprocessed into `out` ([count, 3, S, S]), read a
// few at a time.
void ReadPreprocessed(const FlightReader& flight, const ModelOptions& m, int64_t first, int64_t count,
                      torch::Tensor out) {
  constexpr int64_t kChunk = 64;
  auto raw = torch::empty({std::min(kChunk, count), flight.height(), flight.width(), 3}, torch::kUInt8);
  for (int64_t done = 0; done < count; done += kChunk) {
    const int64_t n = std::min(kChunk, count - done);
    flight.ReadFrames(size_t(first + done), size_t(n), raw.data_ptr<uint8_t>());
    out.narrow(0, done, n).copy_(PreprocessFrames(raw.narrow(0, 0, n), m));
  }
}

void CheckRange(const char* what, int64_t first, int64_t count, int64_t size) {
  if (first < 0 || count < 0 || first + count > size) {
    throw std::out_of_range(std::string("FrameStore::") + what + ": frames " + std::to_string(first) + " + " +
                            std::to_string(count) + " of " + std::to_string(size));
  }
}

}  // namespace

FrameStore::FrameStore(torch::Tensor images) : images_(std::move(images)), size_(images_.size(0)) {}

FrameStore FrameStore::Load(const FlightReader& flight, const ModelOptions& m) {
  const int64_t n = int64_t(flight.size());
  auto images = torch::empty({n, 3, m.image_size, m.image_size});
  ReadPreprocessed(flight, m, 0, n, images);
  return FrameStore(images);
}

FrameStore FrameStore::Stream(std::shared_ptr<const FlightReader> flight, const ModelOptions& m) {
  FrameStore s;
  s.size_ = int64_t(flight->size());
  s.reader_ = std::move(flight);
  s.model_ = m;
  return s;
}

torch::Tensor FrameStore::Window(int64_t first, int64_t count) const {
  CheckRange("Window", first, count, size_);
  if (!streamed()) return images_.narrow(0, first, count);
  auto out = torch::empty({count, 3, model_.image_size, model_.image_size});
  ReadPreprocessed(*reader_, model_, first_ + first, count, out);
  return out;
}

FrameStore FrameStore::Slice(int64_t first, int64_t count) const {
  CheckRange("Slice", first, count, size_);
  FrameStore s = *this;
  if (streamed()) {
    s.first_ = first_ + first;
  } else {
    s.images_ = images_.narrow(0, first, count);
  }
  s.size_ = count;
  return s;
}

}  // namespace lslam::train
