#include "latentslam/synth/box_bvh.h"

#include <algorithm>

namespace lslam::synth {
namespace {

constexpr int kLeafSize = 4;

// Slab test; returns the entry distance or +inf when the ray misses within (0, t_max).
inline float SlabEntry(const float* lo, const float* hi, const Ray& r, float t_max, int* axis) {
  float t0 = 0.0f, t1 = t_max;
  int entry_axis = 0;
  for (int a = 0; a < 3; ++a) {
    float tn = (lo[a] - r.origin[a]) * r.inv_dir[a];
    float tf = (hi[a] - r.origin[a]) * r.inv_dir[a];
    if (tn > tf) std::swap(tn, tf);
    if (tn > t0) {
      t0 = tn;
      entry_axis = a;
    }
    t1 = std::min(t1, tf);
  }
  if (t0 > t1) return std::numeric_limits<float>::infinity();
  if (axis != nullptr) *axis = entry_axis;
  return t0;
}

}  // namespace

BoxBvh::BoxBvh(const std::vector<Box>& boxes) {
  std::vector<int> idx(boxes.size());
  for (size_t i = 0; i < idx.size(); ++i) idx[i] = int(i);
  boxes_ = boxes;
  if (!idx.empty()) Build(idx, 0, int(idx.size()));
  order_ = idx;
  for (size_t i = 0; i < idx.size(); ++i) boxes_[i] = boxes[size_t(idx[i])];
}

namespace {

float Centre(const Box& b, int axis) { return 0.5f * (b.min[axis] + b.max[axis]); }

// Half the surface area of the box lo..hi (the heuristic's measure; empty boxes have none).
float HalfArea(const Eigen::Vector3f& lo, const Eigen::Vector3f& hi) {
  const Eigen::Vector3f d = (hi - lo).cwiseMax(0.0f);
  return d.x() * d.y() + d.y() * d.z() + d.z() * d.x();
}

struct Split {
  int axis = -1;  // -1: none found
  float at = 0;   // boxes whose centre is below this go left
};

// Binned surface-area heuristic over boxes idx[begin, end), whose centres span clo..chi: of
// kBins candidate splits per axis, the one that minimises (area x count) of the two children.
Split BestSplit(const std::vector<Box>& boxes, const std::vector<int>& idx, int begin, int end,
                const Eigen::Vector3f& clo, const Eigen::Vector3f& chi) {
  constexpr int kBins = 12;
  float best_cost = std::numeric_limits<float>::infinity();
  Split best;
  for (int a = 0; a < 3; ++a) {
    const float extent = chi[a] - clo[a];
    if (extent < 1e-6f) continue;
    Eigen::Vector3f blo[kBins], bhi[kBins];
    int count[kBins] = {};
    for (int k = 0; k < kBins; ++k) {
      blo[k] = Eigen::Vector3f::Constant(1e30f);
      bhi[k] = -blo[k];
    }
    for (int i = begin; i < end; ++i) {
      const Box& b = boxes[size_t(idx[size_t(i)])];
      const int k = std::min(kBins - 1, int(float(kBins) * (Centre(b, a) - clo[a]) / extent));
      blo[k] = blo[k].cwiseMin(b.min);
      bhi[k] = bhi[k].cwiseMax(b.max);
      ++count[k];
    }
    for (int split = 1; split < kBins; ++split) {
      Eigen::Vector3f llo = Eigen::Vector3f::Constant(1e30f), lhi = -llo, rlo = llo, rhi = lhi;
      int nl = 0, nr = 0;
      for (int k = 0; k < split; ++k) {
        if (count[k] == 0) continue;
        llo = llo.cwiseMin(blo[k]);
        lhi = lhi.cwiseMax(bhi[k]);
        nl += count[k];
      }
      for (int k = split; k < kBins; ++k) {
        if (count[k] == 0) continue;
        rlo = rlo.cwiseMin(blo[k]);
        rhi = rhi.cwiseMax(bhi[k]);
        nr += count[k];
      }
      if (nl == 0 || nr == 0) continue;
      const float cost = HalfArea(llo, lhi) * float(nl) + HalfArea(rlo, rhi) * float(nr);
      if (cost < best_cost) {
        best_cost = cost;
        best = {a, clo[a] + extent * float(split) / float(kBins)};
      }
    }
  }
  return best;
}

}  // namespace

int BoxBvh::Build(std::vector<int>& idx, int begin, int end) {
  const int id = int(nodes_.size());
  nodes_.push_back({});
  Node n{};
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e30f), hi = -lo;
  Eigen::Vector3f clo = lo, chi = hi;  // bounds of the centres
  for (int i = begin; i < end; ++i) {
    const Box& b = boxes_[size_t(idx[size_t(i)])];
    lo = lo.cwiseMin(b.min);
    hi = hi.cwiseMax(b.max);
    const Eigen::Vector3f c = 0.5f * (b.min + b.max);
    clo = clo.cwiseMin(c);
    chi = chi.cwiseMax(c);
  }
  for (int a = 0; a < 3; ++a) {
    n.lo[a] = lo[a];
    n.hi[a] = hi[a];
  }
  if (end - begin <= kLeafSize) {
    n.first = begin;
    n.count = end - begin;
    nodes_[size_t(id)] = n;
    return id;
  }
  const auto centre = [&](int i, int a) { return Centre(boxes_[size_t(i)], a); };
  const Split split = BestSplit(boxes_, idx, begin, end, clo, chi);
  int mid = (begin + end) / 2;
  if (split.axis >= 0) {
    mid = int(std::partition(idx.begin() + begin, idx.begin() + end,
                             [&](int i) { return centre(i, split.axis) < split.at; }) -
              idx.begin());
  }
  if (mid == begin || mid == end) {  // no useful split: halve by the centres' median
    int axis = 0;
    (chi - clo).maxCoeff(&axis);
    mid = (begin + end) / 2;
    std::nth_element(idx.begin() + begin, idx.begin() + mid, idx.begin() + end,
                     [&](int a, int b) { return centre(a, axis) < centre(b, axis); });
  }
  Build(idx, begin, mid);
  n.first = Build(idx, mid, end);
  n.count = 0;
  nodes_[size_t(id)] = n;
  return id;
}

RayHit BoxBvh::Intersect(const Ray& ray, float t_max) const {
  constexpr float kMiss = std::numeric_limits<float>::infinity();
  RayHit hit;
  hit.t = t_max;
  if (nodes_.empty()) return hit;
  // Each stack entry keeps the distance at which the ray enters its node, so a node is tested
  // once and skipped when a nearer hit has been found since it was pushed.
  struct Entry {
    int node;
    float t;
  };
  Entry stack[64];
  int top = 0;
  if (SlabEntry(nodes_[0].lo, nodes_[0].hi, ray, hit.t, nullptr) != kMiss) stack[top++] = {0, 0.0f};
  while (top > 0) {
    const Entry e = stack[--top];
    if (e.t >= hit.t) continue;
    const Node& n = nodes_[size_t(e.node)];
    if (n.count > 0) {
      for (int i = n.first; i < n.first + n.count; ++i) {
        const Box& b = boxes_[size_t(i)];
        int axis = 0;
        const float t = SlabEntry(b.min.data(), b.max.data(), ray, hit.t, &axis);
        if (t > 0.0f && t < hit.t) {
          hit.t = t;
          hit.box = order_[size_t(i)];
          hit.axis = axis;
        }
      }
      continue;
    }
    // Visit the nearer child first: push the farther one below it.
    const int left = e.node + 1, right = n.first;
    const float tl = SlabEntry(nodes_[size_t(left)].lo, nodes_[size_t(left)].hi, ray, hit.t, nullptr);
    const float tr = SlabEntry(nodes_[size_t(right)].lo, nodes_[size_t(right)].hi, ray, hit.t, nullptr);
    if (tl <= tr) {
      if (tr != kMiss) stack[top++] = {right, tr};
      if (tl != kMiss) stack[top++] = {left, tl};
    } else {
      if (tl != kMiss) stack[top++] = {left, tl};
      if (tr != kMiss) stack[top++] = {right, tr};
    }
  }
  return hit;
}

}  // namespace lslam::synth
