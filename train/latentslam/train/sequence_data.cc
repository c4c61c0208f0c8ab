#include "latentslam/train/sequence_data.h"

#include <algorithm>

#include "latentslam/io/flight.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/random.h"

namespace lslam::train {

FlightFrames LoadFlightFrames(const std::string& path, const ModelOptions& m, size_t index, bool stream) {
  const auto reader = std::make_shared<const FlightReader>(path);
  const FlightReader& flight = *reader;
  CheckFlightActions(flight, m);
  const auto& tracks = flight.tracks();
  const int64_t n = int64_t(flight.size());
  FlightFrames out;
  out.path = path;
  out.frames = stream ? FrameStore::Stream(reader, m) : FrameStore::Load(flight, m);
  out.prev_actions = torch::zeros({n, int64_t(m.action_size)});  // a flight without commands: zeros
  if (HasCommands(tracks) && n > 1) {
    const auto actions =
        torch::from_blob(const_cast<float*>(tracks.actions.data()), {n, int64_t(m.action_size)}, torch::kFloat32);
    out.prev_actions.narrow(0, 1, n - 1).copy_(actions.narrow(0, 0, n - 1));
  }
  out.place = DeadReckonedTrack(index, tracks.timestamps, tracks.odometry.size() > 0 ? tracks.odometry.data() : nullptr,
                                size_t(n));
  return out;
}

WindowSampler::WindowSampler(const std::vector<FlightFrames>& flights, int length, int batch_size, uint64_t seed)
    : flights_(flights), length_(length), batch_size_(batch_size), seed_(seed) {
  StartEpoch(0);
}

void WindowSampler::PairPlaces(const PlaceOptions& options) {
  same_place_.clear();
  for (const FlightFrames& f : flights_) same_place_.push_back(SamePlaceFrames(f.place, options));
}

void WindowSampler::StartEpoch(int epoch) {
  epoch_ = epoch;
  Random rng(seed_ * 0x100000001B3ull + uint64_t(epoch));
  plan_.clear();
  for (size_t f = 0; f < flights_.size(); ++f) {
    const int64_t n = flights_[f].frames.size();
    if (n < length_) continue;
    for (int64_t start = rng.Int(0, length_ - 1); start + length_ <= n; start += length_) {
      plan_.emplace_back(f, start);
    }
  }
  for (size_t i = plan_.size(); i > 1; --i) std::swap(plan_[i - 1], plan_[size_t(rng.Next() % i)]);
}

size_t WindowSampler::batches() const { return plan_.size() / size_t(batch_size_); }

Batch WindowSampler::Assemble(const std::vector<std::pair<size_t, int64_t>>& windows) const {
  std::vector<torch::Tensor> frames, actions;
  for (const auto& [f, start] : windows) {
    frames.push_back(flights_[f].frames.Window(start, length_));
    actions.push_back(flights_[f].prev_actions.narrow(0, start, length_));
  }
  Batch b{torch::stack(frames), torch::stack(actions), {}};
  for (const auto& [f, start] : windows) b.ends.push_back(flights_[f].place.frame(size_t(start + length_ - 1)));
  return b;
}

Batch WindowSampler::Get(size_t index) const { return Get(index, 0, size_t(batch_size_)); }

Batch WindowSampler::Get(size_t index, size_t first, size_t count) const {
  if (plan_.empty()) throw std::logic_error("WindowSampler::Get: no windows in this epoch");
  std::vector<std::pair<size_t, int64_t>> windows;
  const auto planned = [&](size_t slot) { return plan_[(index * size_t(batch_size_) + slot) % plan_.size()]; };
  for (size_t slot = first; slot < first + count; ++slot) {
    windows.push_back(planned(slot));
    if (same_place_.empty() || slot % 2 == 0) continue;
    const auto [f, start] = planned(slot - 1);  // the partner of window slot - 1
    std::vector<int32_t> ends;                  // its last frame's places that end a whole window
    for (const int32_t j : same_place_[f][size_t(start + length_ - 1)]) {
      if (j >= length_ - 1) ends.push_back(j);
    }
    if (ends.empty()) continue;
    Random rng(seed_ * 0x100000001B3ull + uint64_t(epoch_) * 0x9E3779B97F4A7C15ull + index * 4099 + slot);
    windows.back() = {f, int64_t(ends[size_t(rng.Next() % ends.size())]) - length_ + 1};
  }
  return Assemble(windows);
}

std::vector<Batch> WindowSampler::FixedBatches(int max_windows) const {
  std::vector<std::pair<size_t, int64_t>> all;
  for (size_t f = 0; f < flights_.size(); ++f) {
    for (int64_t s = 0; s + length_ <= flights_[f].frames.size(); s += length_) all.emplace_back(f, s);
  }
  if (int(all.size()) > max_windows) {  // spread the kept windows over all of them
    std::vector<std::pair<size_t, int64_t>> kept;
    for (int i = 0; i < max_windows; ++i) kept.push_back(all[size_t(i) * all.size() / size_t(max_windows)]);
    all = kept;
  }
  std::vector<Batch> out;
  for (size_t i = 0; i < all.size(); i += size_t(batch_size_)) {
    out.push_back(Assemble({all.begin() + long(i), all.begin() + long(std::min(all.size(), i + size_t(batch_size_)))}));
  }
  return out;
}

}  // namespace lslam::train
