#include "latentslam/slam/action_motion_model.h"

#include <gtest/gtest.h>

#include "latentslam/util/random.h"

namespace lslam {
namespace {

// A drone-like linear command-to-motion map with noise is learnt and predicts unseen commands.
TEST(ActionMotionModelTest, LearnsALinearCommandToMotionMap) {
  ActionMotionModel model(4);
  Random rng(4);
  const auto truth = [](const float* a) { return Motion{0.02 - 0.08 * a[1], -0.05 * a[2], 0.07 * a[0]}; };
  EXPECT_EQ(model.Predict(nullptr).forward_m, 0.0);  // nothing learnt: no motion
  for (int n = 0; n < 400; ++n) {
    const float a[4] = {float(rng.Uniform(-1, 1)), float(rng.Uniform(-1, 1)), float(rng.Uniform(-1, 1)), 0.5f};
    Motion m = truth(a);
    m.forward_m += 0.002 * rng.Normal();
    model.Learn(a, m);
  }
  const float test[4] = {0.3f, -0.6f, 0.2f, 0.5f};
  const Motion p = model.Predict(test), t = truth(test);
  EXPECT_NEAR(p.forward_m, t.forward_m, 2e-3);
  EXPECT_NEAR(p.left_m, t.left_m, 2e-3);
  EXPECT_NEAR(p.yaw_rad, t.yaw_rad, 2e-3);
}

}  // namespace
}  // namespace lslam
