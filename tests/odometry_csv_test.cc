#include "latentslam/source/odometry_csv.h"

#include <gtest/gtest.h>

#include <cctype>
#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

TEST(OdometryCsvTest, ReadsPosesInAnyColumnOrderWithTimestamps) {
  const auto p = testing::TestDir("odomcsv") / "odometry.csv";
  std::ofstream(p) << "timestamp,yaw,y,x,z,extra\n0.0,0.1,2,1,0.5,q\n0.25,0.2,2.5,1.5,0.5,q\n";
  const CsvOdometry o = ReadOdometryCsv(p.string(), 2, "imgs");
  EXPECT_FALSE(o.velocity);
  ASSERT_EQ(o.poses.size(), 2u);
  EXPECT_FLOAT_EQ(o.poses[1][0], 1.5f);
  EXPECT_FLOAT_EQ(o.poses[1][1], 2.5f);
  EXPECT_FLOAT_EQ(o.poses[1][3], 0.2f);
  ASSERT_EQ(o.timestamps.size(), 2u);
  EXPECT_DOUBLE_EQ(o.timestamps[1], 0.25);
}

TEST(OdometryCsvTest, VelocityColumnsAndErrorsNamingLineAndColumn) {
  const auto dir = testing::TestDir("odomcsv-vel");
  std::ofstream(dir / "v.csv") << "vx,vy,vyaw\n0.5,0,0.1\n";
  EXPECT_TRUE(ReadOdometryCsv((dir / "v.csv").string(), 1, "imgs").velocity);
  std::ofstream(dir / "bad.csv") << "x,y,yaw\n1,2,3\n1,two,3\n";
  const std::string msg = testing::ErrorOf<DataError>([&] { ReadOdometryCsv((dir / "bad.csv").string(), 2, "imgs"); });
  EXPECT_NE(msg.find("bad.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("y"), std::string::npos) << msg;
}

TEST(OdometryCsvTest, ExtraFieldsAndBinaryContentAreRefusedInOneReadableLine) {
  const auto dir = testing::TestDir("odomcsv-extra");
  std::ofstream(dir / "extra.csv") << "x,y,yaw\n1,2,3\n1,2,3,4\n";
  EXPECT_EQ(testing::ErrorOf<DataError>([&] { ReadOdometryCsv((dir / "extra.csv").string(), 2, "imgs"); }),
            (dir / "extra.csv").string() + ": line 3: has 4 fields, the header 3");
  std::string binary = "x,y,yaw\n1,\x01\x02\x7f";
  binary += std::string(200, '\xff') + ",3\n";
  std::ofstream(dir / "binary.csv", std::ios::binary) << binary;
  const std::string msg =
      testing::ErrorOf<DataError>([&] { ReadOdometryCsv((dir / "binary.csv").string(), 1, "imgs"); });
  testing::ExpectOneLineWith(msg, {"binary.csv: line 2, column y: '????????", "...' is not a finite number"});
  EXPECT_LT(msg.size(), (dir / "binary.csv").string().size() + 120) << msg;
  for (const char c : msg) EXPECT_TRUE(std::isprint(static_cast<unsigned char>(c))) << msg;
}

// Issue 25: values were checked as doubles but stored as floats: yaw=-1e39 or vx=1e39 became
// -Inf, then NaN poses and null in map.json. Each column has its bounds now.
TEST(OdometryCsvTest, ValuesOutsideTheirColumnsBoundsAreRefused) {
  const auto dir = testing::TestDir("odomcsv-bounds");
  const auto error = [&](const std::string& text) {
    std::ofstream(dir / "o.csv") << text;
    return testing::ErrorOf<DataError>([&] { ReadOdometryCsv((dir / "o.csv").string(), 2, "imgs"); });
  };
  const std::string f = (dir / "o.csv").string();
  EXPECT_EQ(error("x,y,yaw\n0,0,0\n1,2,-1e39\n"), f + ": line 3, column yaw: -1e39 is outside [-10000, 10000] rad");
  EXPECT_EQ(error("vx,vy,vyaw\n1e39,0,0\n0,0,0\n"), f + ": line 2, column vx: 1e39 is outside [-100, 100] m/s");
  EXPECT_EQ(error("vx,vy,vyaw\n0,0,0\n0,0,101\n"), f + ": line 3, column vyaw: 101 is outside [-100, 100] rad/s");
  EXPECT_EQ(error("x,y,z,yaw\n0,0,0,0\n0,0,-3.5e38,0\n"),
            f + ": line 3, column z: -3.5e38 is outside [-100000, 100000] m");
  EXPECT_EQ(error("x,y,yaw,timestamp\n0,0,0,1.7e18\n0,0,0,1.8e18\n"),
            f + ": line 2, column timestamp: 1.7e18 is outside [-1e+11, 1e+11] s");
  // At the bounds: accepted, and stored exactly enough.
  EXPECT_EQ(error("x,y,z,yaw\n100000,-100000,0,10000\n0,0,0,-10000\n"), "");
  const CsvOdometry o = ReadOdometryCsv((dir / "o.csv").string(), 2, "imgs");
  EXPECT_EQ(o.poses[0], Eigen::Vector4f(1e5f, -1e5f, 0, 1e4f));
}

}  // namespace
}  // namespace lslam
