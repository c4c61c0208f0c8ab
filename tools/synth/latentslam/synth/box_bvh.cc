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
  int axis = 0;
  (chi - clo).maxCoeff(&axis);
  const int mid = (begin + end) / 2;
  std::nth_element(idx.begin() + begin, idx.begin() + mid, idx.begin() + end, [&](int a, int b) {
    return boxes_[size_t(a)].min[axis] + boxes_[size_t(a)].max[axis] <
           boxes_[size_t(b)].min[axis] + boxes_[size_t(b)].max[axis];
  });
  Build(idx, begin, mid);
  n.first = Build(idx, mid, end);
  n.count = 0;
  nodes_[size_t(id)] = n;
  return id;
}

RayHit BoxBvh::Intersect(const Ray& ray, float t_max) const {
  RayHit hit;
  hit.t = t_max;
  if (nodes_.empty()) return hit;
  int stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& n = nodes_[size_t(stack[--top])];
    if (SlabEntry(n.lo, n.hi, ray, hit.t, nullptr) == std::numeric_limits<float>::infinity()) continue;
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
    const int left = int(&n - nodes_.data()) + 1, right = n.first;
    const Node& l = nodes_[size_t(left)];
    const Node& r = nodes_[size_t(right)];
    const float tl = SlabEntry(l.lo, l.hi, ray, hit.t, nullptr);
    const float tr = SlabEntry(r.lo, r.hi, ray, hit.t, nullptr);
    if (tl <= tr) {
      if (tr != std::numeric_limits<float>::infinity()) stack[top++] = right;
      if (tl != std::numeric_limits<float>::infinity()) stack[top++] = left;
    } else {
      if (tl != std::numeric_limits<float>::infinity()) stack[top++] = left;
      if (tr != std::numeric_limits<float>::infinity()) stack[top++] = right;
    }
  }
  return hit;
}

}  // namespace lslam::synth
