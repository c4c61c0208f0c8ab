#include "latentslam/io/frame_log.h"

#include <gtest/gtest.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

FrameResult Result(int cell, bool created, int best, double distance, int experience, bool closure) {
  FrameResult r;
  r.view.cell = cell, r.view.created = created, r.view.best_cell = best, r.view.best_distance = distance;
  r.experience.experience = experience, r.experience.loop_closure = closure;
  r.odometry.reset = closure;
  return r;
}

TEST(FrameLogTest, RowsReadBackAsWritten) {
  const fs::path p = testing::TestDir("framelog") / "frames.jsonl";
  {
    FrameLogWriter w(p);
    w.Add(0, 0.0, Result(0, true, -1, 0, 0, false));
    w.Add(1, 0.1, Result(0, false, 0, 0.015, 3, true));
    EXPECT_FALSE(fs::exists(p)) << "nothing at the final name before Commit";
    w.Commit();
  }
  const auto rows = ReadFrameLog(p);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_TRUE(rows[0].new_cell);
  EXPECT_EQ(rows[0].best_cell, -1);
  EXPECT_TRUE(std::isinf(rows[0].distance)) << "no older cell: no distance";
  EXPECT_EQ(rows[1].frame, 1);
  EXPECT_DOUBLE_EQ(rows[1].timestamp, 0.1);
  EXPECT_DOUBLE_EQ(rows[1].distance, 0.015);
  EXPECT_EQ(rows[1].experience, 3);
  EXPECT_TRUE(rows[1].loop_closure);
  EXPECT_TRUE(rows[1].odometry_reset);
}

TEST(FrameLogTest, AnUncommittedLogLeavesNoFile) {
  const fs::path dir = testing::TestDir("framelog-abandon");
  {
    FrameLogWriter w(dir / "frames.jsonl");
    w.Add(0, 0.0, Result(0, true, -1, 0, 0, false));
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(FrameLogTest, ABadLineIsNamed) {
  const fs::path p = testing::TestDir("framelog-bad") / "frames.jsonl";
  std::ofstream(p) << "{\"frame\": 0}\n{not json\n";
  const std::string msg = testing::ErrorOf<DataError>([&] { ReadFrameLog(p); });
  EXPECT_NE(msg.find(p.string() + ": line 2: not valid JSON"), std::string::npos) << msg;
}

}  // namespace
}  // namespace lslam
