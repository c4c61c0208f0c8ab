#include "latentslam/util/alignment.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

namespace lslam {
namespace {

TEST(AlignmentTest, RecoversAShiftedRotatedScaledTrack) {
  std::vector<Eigen::Vector2d> a, b;
  const double angle = 0.7, scale = 1.3;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(angle).toRotationMatrix();
  for (int i = 0; i < 50; ++i) {
    a.emplace_back(std::cos(i * 0.3) * 4 + i * 0.1, std::sin(i * 0.2) * 3);
    b.push_back(scale * r * a.back() + Eigen::Vector2d(5, -2));
  }
  const Similarity2 t = AlignSimilarity(a, b);
  EXPECT_NEAR(t.scale, scale, 1e-9);
  EXPECT_NEAR(std::atan2(t.rotation(1, 0), t.rotation(0, 0)), angle, 1e-9);
  EXPECT_NEAR(t.translation.x(), 5, 1e-9);
  const AlignmentError e = ResidualError(t, a, b);
  EXPECT_LT(e.rms, 1e-9);
  // One point off by 2 m: the max error sees it, the RMS spreads it.
  b[10] += Eigen::Vector2d(2, 0);
  const AlignmentError e2 = ResidualError(AlignSimilarity(a, b), a, b);
  EXPECT_GT(e2.max, 1.5);
  EXPECT_LT(e2.rms, 0.5);
}

}  // namespace
}  // namespace lslam
