#include "latentslam/source/flight_source.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using testing::ErrorOf;
using testing::ExpectOneLineWith;

const std::string kReal = testing::RealDataDir();

TEST(FlightSourceTest, FlightGivesEveryFrameBitExactly) {
  const fs::path dir = testing::TestDir("frame-source-flight");
  for (const bool gt : {true, false}) {
    const testing::SampleFlight f = testing::MakeSampleFlight(11, 9, 14, gt);
    const fs::path path = dir / (gt ? "gt.h5" : "nogt.h5");
    testing::WriteSampleFlight(path, f);
    auto source = OpenFlightSource(path.string());
    EXPECT_EQ(source->action_names(), f.tracks.action_names);
    EXPECT_NEAR(source->frame_rate_hz(), 10.0, 1e-6);
    EXPECT_NE(source->label().find(path.string()), std::string::npos);
    Frame frame;
    size_t n = 0;
    const size_t bytes = 9 * 14 * 3;
    const uchar* buffer = nullptr;
    while (source->Next(frame)) {
      const auto r = static_cast<Eigen::Index>(n);
      ASSERT_LT(n, f.size());
      EXPECT_EQ(frame.index, static_cast<int64_t>(n));
      EXPECT_EQ(frame.timestamp, f.tracks.timestamps[n]);
      ASSERT_EQ(frame.rgb.type(), CV_8UC3);
      ASSERT_EQ(frame.rgb.rows, 9);
      ASSERT_EQ(frame.rgb.cols, 14);
      ASSERT_TRUE(frame.rgb.isContinuous());
      EXPECT_EQ(std::memcmp(frame.rgb.data, f.rgb.data() + n * bytes, bytes), 0) << "frame " << n;
      if (n > 0) {
        EXPECT_EQ(frame.rgb.data, buffer) << "the frame buffer is reused";
      }
      buffer = frame.rgb.data;
      ASSERT_TRUE(frame.odometry.has_value());
      EXPECT_EQ(*frame.odometry, Eigen::Vector4f(f.tracks.odometry.row(r).transpose()));
      ASSERT_EQ(frame.action.size(), 4u);
      for (int a = 0; a < 4; ++a) EXPECT_EQ(frame.action[size_t(a)], f.tracks.actions(r, a));
      ASSERT_EQ(frame.groundtruth.has_value(), gt);
      if (gt) {
        EXPECT_EQ(*frame.groundtruth, Eigen::VectorXf(f.tracks.groundtruth.row(r).transpose()));
      }
      ++n;
    }
    EXPECT_EQ(n, f.size());
    EXPECT_FALSE(source->Next(frame)) << "stays at the end";
  }
}

TEST(FlightSourceTest, BadFlightIsADataError) {
  const fs::path path = testing::TestDir("frame-source-badflight") / "missing.h5";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenFlightSource(path.string()); }), {path.string()});
}
}  // namespace
}  // namespace lslam
