#include "latentslam/source/frame_rate.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace lslam {
namespace {

TEST(FrameRateTest, MedianRateIgnoresOneLongGap) {
  EXPECT_NEAR(MedianRate({0.0, 0.1, 0.2, 5.0, 5.1}, 7), 10.0, 1e-9);
  EXPECT_DOUBLE_EQ(MedianRate({3.0}, 7), 7.0);
  EXPECT_THROW(CheckRate(0.0, "video"), std::invalid_argument);
  EXPECT_NO_THROW(CheckRate(30.0, "video"));
}

}  // namespace
}  // namespace lslam
