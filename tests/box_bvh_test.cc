#include "latentslam/synth/box_bvh.h"

#include <gtest/gtest.h>

#include "latentslam/util/random.h"

namespace lslam::synth {
namespace {

// The BVH finds exactly what testing every box finds.
TEST(BoxBvhTest, MatchesBruteForce) {
  Random rng(3);
  std::vector<Box> boxes;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3f lo(float(rng.Uniform(0, 20)), float(rng.Uniform(0, 20)), float(rng.Uniform(0, 3)));
    const Eigen::Vector3f size(float(rng.Uniform(0.05, 1.5)), float(rng.Uniform(0.05, 1.5)),
                               float(rng.Uniform(0.05, 1)));
    boxes.push_back(Box{lo, lo + size, {0, 0, 0}, Material::kPlain});
  }
  const BoxBvh bvh(boxes);
  int hits = 0;
  for (int k = 0; k < 3000; ++k) {
    Ray ray;
    ray.origin = {float(rng.Uniform(-1, 21)), float(rng.Uniform(-1, 21)), float(rng.Uniform(0, 3))};
    ray.dir = {float(rng.Normal()), float(rng.Normal()), float(rng.Normal() * 0.3)};
    ray.inv_dir = ray.dir.cwiseInverse();
    float best = 100.0f;
    int best_box = -1;
    for (size_t i = 0; i < boxes.size(); ++i) {  // brute force slab test
      float t0 = 0, t1 = best;
      for (int a = 0; a < 3; ++a) {
        float tn = (boxes[i].min[a] - ray.origin[a]) / ray.dir[a];
        float tf = (boxes[i].max[a] - ray.origin[a]) / ray.dir[a];
        if (tn > tf) std::swap(tn, tf);
        t0 = std::max(t0, tn);
        t1 = std::min(t1, tf);
      }
      if (t0 <= t1 && t0 > 0 && t0 < best) {
        best = t0;
        best_box = int(i);
      }
    }
    const RayHit hit = bvh.Intersect(ray, 100.0f);
    ASSERT_EQ(hit.box, best_box) << "ray " << k;
    if (best_box >= 0) {
      EXPECT_NEAR(hit.t, best, 1e-4f);
      ++hits;
    }
  }
  EXPECT_GT(hits, 300);  // the comparison covered many real hits
}

}  // namespace
}  // namespace lslam::synth
