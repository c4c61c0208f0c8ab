#include "latentslam/train/place_loss.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "latentslam/slam/dead_reckoning.h"

namespace lslam::train {

PlaceFrame PlaceTrack::frame(size_t i) const {
  PlaceFrame f{flight, timestamps.at(i), std::nullopt};
  if (!poses.empty()) f.pose = poses.at(i);
  return f;
}

PlaceTrack PlaceTrack::Slice(size_t first, size_t count) const {
  if (first > timestamps.size() || count > timestamps.size() - first) {
    throw std::out_of_range("PlaceTrack::Slice: frames " + std::to_string(first) + " + " + std::to_string(count) +
                            " of " + std::to_string(timestamps.size()));
  }
  PlaceTrack t{flight, {}, {}};
  const auto part = [&](const auto& v) {
    return std::decay_t<decltype(v)>(v.begin() + long(first), v.begin() + long(first + count));
  };
  t.timestamps = part(timestamps);
  if (!poses.empty()) t.poses = part(poses);
  return t;
}

PlaceTrack DeadReckonedTrack(size_t flight, const std::vector<double>& timestamps, const float* odometry,
                             size_t frames) {
  PlaceTrack t{flight, timestamps, {}};
  bool moves = false;
  for (size_t i = 1; odometry != nullptr && i < frames && !moves; ++i) {
    moves = !std::equal(odometry, odometry + 4, odometry + 4 * i);
  }
  if (!moves) return t;
  DeadReckoning dr{OdometryOptions{}};
  for (size_t i = 0; i < frames; ++i) {
    const float* o = odometry + 4 * i;  // x, y, z, yaw
    dr.Step({o[0], o[1], o[3]}, nullptr, 0);
    t.poses.push_back(dr.pose());
  }
  return t;
}

PlacePair Classify(const PlaceFrame& a, const PlaceFrame& b, const PlaceOptions& o) {
  if (a.flight != b.flight || !a.pose || !b.pose) return PlacePair::kNone;
  const double d = std::hypot(a.pose->x - b.pose->x, a.pose->y - b.pose->y);
  if (d > o.far_m) return PlacePair::kApart;
  const double turn = std::abs(std::remainder(a.pose->yaw - b.pose->yaw, 2 * M_PI));
  const bool same =
      d <= o.radius_m && turn <= o.heading_deg * M_PI / 180.0 && std::abs(a.timestamp - b.timestamp) >= o.gap_s;
  return same ? PlacePair::kSame : PlacePair::kNone;
}

std::vector<std::vector<int32_t>> SamePlaceFrames(const PlaceTrack& t, const PlaceOptions& o) {
  std::vector<std::vector<int32_t>> out(t.timestamps.size());
  std::vector<int32_t> all;
  for (size_t i = 0; i < t.poses.size(); ++i) {
    const PlaceFrame a = t.frame(i);
    all.clear();
    for (size_t j = 0; j < t.poses.size(); ++j) {
      if (Classify(a, t.frame(j), o) == PlacePair::kSame) all.push_back(int32_t(j));
    }
    const size_t keep = std::min(all.size(), kMostSamePlaceFrames);  // spread over all of them
    for (size_t k = 0; k < keep; ++k) out[i].push_back(all[k * all.size() / keep]);
  }
  return out;
}

PlaceLoss WindowPlaceLoss(const torch::Tensor& means, const std::vector<PlaceFrame>& frames, const PlaceOptions& o) {
  const int64_t b = means.size(0);
  auto same = torch::zeros({b, b}), apart = torch::zeros({b, b});
  PlaceLoss out;
  for (int64_t i = 0; i < b; ++i) {
    for (int64_t j = i + 1; j < b; ++j) {
      const PlacePair p = Classify(frames[size_t(i)], frames[size_t(j)], o);
      if (p == PlacePair::kSame) same[i][j] = 1, ++out.same;
      if (p == PlacePair::kApart) apart[i][j] = 1, ++out.apart;
    }
  }
  namespace F = torch::nn::functional;
  const auto unit = F::normalize(means.to(torch::kFloat32), F::NormalizeFuncOptions().dim(1).eps(1e-12));
  const auto distance = 1.0 - unit.matmul(unit.t());  // cosine distance, [B, B]
  out.loss = torch::zeros({});
  if (out.same > 0) out.loss = out.loss + (distance * same).sum() / double(out.same);
  if (out.apart > 0) out.loss = out.loss + ((o.margin - distance).clamp_min(0) * apart).sum() / double(out.apart);
  return out;
}

}  // namespace lslam::train
