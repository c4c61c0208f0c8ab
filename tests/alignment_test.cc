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
  const Similarity2 t = Align(a, b, Alignment::kSimilarity);
  EXPECT_NEAR(t.scale, scale, 1e-9);
  EXPECT_NEAR(std::atan2(t.rotation(1, 0), t.rotation(0, 0)), angle, 1e-9);
  EXPECT_NEAR(t.translation.x(), 5, 1e-9);
  const AlignmentError e = ResidualError(t, a, b);
  EXPECT_LT(e.rms, 1e-9);
  // One point off by 2 m: the max error sees it, the RMS spreads it.
  b[10] += Eigen::Vector2d(2, 0);
  const AlignmentError e2 = ResidualError(Align(a, b, Alignment::kSimilarity), a, b);
  EXPECT_GT(e2.max, 1.5);
  EXPECT_LT(e2.rms, 0.5);
}

// AlignTrack is the best transform and the error left after it, in one call.
TEST(AlignmentTest, AlignTrackIsTheTransformAndItsError) {
  std::vector<Eigen::Vector2d> a, b;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(1.1).toRotationMatrix();
  for (int i = 0; i < 20; ++i) {
    a.emplace_back(i * 0.5, std::sin(i * 0.4));
    b.push_back(r * a.back() + Eigen::Vector2d(3, 1));
  }
  b[4] += Eigen::Vector2d(0, 1);
  const TrackAlignment t = AlignTrack(a, b, Alignment::kRigid);
  const Similarity2 expected = Align(a, b, Alignment::kRigid);
  EXPECT_EQ(t.transform.rotation, expected.rotation);
  EXPECT_EQ(t.transform.translation, expected.translation);
  EXPECT_EQ(t.transform.scale, 1.0);
  EXPECT_EQ(t.error.rms, ResidualError(expected, a, b).rms);
  EXPECT_EQ(t.error.max, ResidualError(expected, a, b).max);
  EXPECT_GT(t.error.max, 0.5);  // the displaced point
}

// A rigid alignment keeps the scale: it recovers a shifted, rotated track exactly, and a map that
// has lost its shape (here shrunk to a tenth) keeps its error, where the similarity hides it.
TEST(AlignmentTest, RigidAlignmentKeepsTheScale) {
  std::vector<Eigen::Vector2d> a, b, shrunk;
  const Eigen::Matrix2d r = Eigen::Rotation2Dd(-0.4).toRotationMatrix();
  for (int i = 0; i < 50; ++i) {
    a.emplace_back(std::cos(i * 0.3) * 4 + i * 0.1, std::sin(i * 0.2) * 3);
    b.push_back(r * a.back() + Eigen::Vector2d(-1, 3));
    shrunk.push_back(0.1 * a.back());
  }
  const Similarity2 t = Align(a, b, Alignment::kRigid);
  EXPECT_EQ(t.scale, 1.0);
  EXPECT_NEAR(std::atan2(t.rotation(1, 0), t.rotation(0, 0)), -0.4, 1e-9);
  EXPECT_LT(ResidualError(t, a, b).rms, 1e-9);
  const double rigid = ResidualError(Align(shrunk, b, Alignment::kRigid), shrunk, b).rms;
  const double similarity = ResidualError(Align(shrunk, b, Alignment::kSimilarity), shrunk, b).rms;
  EXPECT_LT(similarity, 1e-9);
  EXPECT_GT(rigid, 2.0);
}

}  // namespace
}  // namespace lslam
