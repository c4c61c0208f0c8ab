#include "latentslam/io/odometry_csv.h"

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
  const std::string msg = testing::ErrorOf<DataError>([&] { ReadOdometryCsv((dir / "binary.csv").string(), 1, "imgs"); });
  testing::ExpectOneLineWith(msg, {"binary.csv: line 2, column y: '????????", "...' is not a finite number"});
  EXPECT_LT(msg.size(), (dir / "binary.csv").string().size() + 120) << msg;
  for (const char c : msg) EXPECT_TRUE(std::isprint(static_cast<unsigned char>(c))) << msg;
}

}  // namespace
}  // namespace lslam
