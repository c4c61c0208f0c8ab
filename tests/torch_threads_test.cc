#include "latentslam/infer/torch_threads.h"

#include <gtest/gtest.h>

#include <thread>

namespace lslam::infer {
namespace {

TEST(TorchThreadsTest, SetsWhatWasAskedAndZeroMeansEveryCore) {
  EXPECT_EQ(SetTorchThreads(1), 1);
  EXPECT_EQ(SetTorchThreads(2), 2);
  EXPECT_EQ(SetTorchThreads(0), static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(TorchThreads(), static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace
}  // namespace lslam::infer
