// A bounding-volume hierarchy over axis-aligned boxes, for casting camera rays into the scene.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "latentslam/synth/scene.h"

namespace lslam::synth {

struct Ray {
  Eigen::Vector3f origin;
  Eigen::Vector3f dir;      // need not be unit length; t is in units of |dir|
  Eigen::Vector3f inv_dir;  // 1 / dir, componentwise
};

struct RayHit {
  float t = 0;
  int box = -1;  // index into the boxes the BVH was built from, -1 for none
  int axis = 0;  // the hit face's normal axis (0, 1, 2)
};

class BoxBvh {
 public:
  explicit BoxBvh(const std::vector<Box>& boxes);

  // The nearest box hit with 0 < t < t_max, if any (hit.box == -1 otherwise).
  RayHit Intersect(const Ray& ray, float t_max) const;

  size_t node_count() const { return nodes_.size(); }

 private:
  struct Node {
    float lo[3], hi[3];
    int32_t first;  // leaf: first index into order_; inner: index of the right child
    int32_t count;  // leaf: number of boxes (> 0); inner: 0 (left child is the next node)
  };
  int Build(std::vector<int>& idx, int begin, int end);

  std::vector<Box> boxes_;  // copied in leaf order, so leaves read contiguous memory
  std::vector<int> order_;  // boxes_[i] is the input's order_[i]
  std::vector<Node> nodes_;
};

}  // namespace lslam::synth
