#include "latentslam/eval/place_recognition.h"

#include <gtest/gtest.h>

namespace lslam {
namespace {

TEST(PlaceRecognitionTest, RecallAtOneAndCurve) {
  // Four queries: 0 and 1 right (distances 0.1, 0.2), 2 wrong (0.15), 3 without a match.
  const auto r = ScorePlaceRecognition({5, 6, 9, -1}, {0.1, 0.2, 0.15, 0.0}, {{4, 5}, {6}, {7, 8}, {1}});
  EXPECT_EQ(r.queries, 4);
  EXPECT_EQ(r.correct_at_1, 2);
  EXPECT_DOUBLE_EQ(r.recall_at_1, 0.5);
  ASSERT_EQ(r.curve.size(), 3u);
  EXPECT_DOUBLE_EQ(r.curve[0].precision, 1.0);  // 0.1: one right
  EXPECT_DOUBLE_EQ(r.curve[1].precision, 0.5);  // 0.15: the wrong one
  EXPECT_DOUBLE_EQ(r.curve[2].precision, 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(r.curve[2].recall, 0.5);
  // Trapezoids: (0.25 - 0) * (1 + 1) / 2 + (0.25 - 0.25) * ... + (0.5 - 0.25) * (0.5 + 2/3) / 2.
  EXPECT_NEAR(r.pr_auc, 0.25 + 0.25 * (0.5 + 2.0 / 3.0) / 2, 1e-12);
}

}  // namespace
}  // namespace lslam
