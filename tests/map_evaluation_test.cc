// lslam-eval on real tiny runs: the side-by-side report, and runs that do not fit the flight.
#include "latentslam/eval/map_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <iterator>

#include "flight_fixtures.h"
#include "latentslam/io/run_manifest.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

TEST(MapEvaluationTest, ReportsEveryRunSideBySide) {
  const fs::path dir = testing::TestDir("eval-tiny");
  const std::string flight = (dir / "tiny.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* kind : {"latent", "template"}) {
    r = testing::RunCommand(App("run") + " --log-level warn --view-cells " + kind + " --flight " + flight + " --out " +
                            (dir / kind).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "latent").string() + " --run " +
                          (dir / "template").string() + " --flight " + flight + " --out " + (dir / "report").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "report" / "report.json");
  const Json report = Json::parse(in);
  ASSERT_EQ(report["runs"].size(), 2u);
  for (const auto& run : report["runs"]) {
    for (const char* k : {"precision", "recall", "pr_auc", "far_merges", "map_error_m", "odometry_error_m", "counts",
                          "latency_ms", "pr_curve"}) {
      EXPECT_TRUE(run.contains(k)) << k;
    }
    EXPECT_EQ(run["frames"], 300);
    EXPECT_GE(run["precision"].get<double>(), 0.0);
    EXPECT_LE(run["recall"].get<double>(), 1.0);
    EXPECT_GT(run["odometry_error_m"]["rms"].get<double>(), 0.0);
  }
  EXPECT_EQ(report["runs"][0]["view_cells"], "latent");
  EXPECT_EQ(report["runs"][1]["view_cells"], "template");
  for (const char* f : {"report.md", "pr_curves.png", "maps/latent.png", "maps/template.png", "config.json"}) {
    EXPECT_TRUE(fs::exists(dir / "report" / f)) << f;
  }
  // The same run against a flight it did not map (fewer frames) is refused.
  testing::WriteSampleFlight(dir / "short.h5", testing::MakeSampleFlight(50, 8, 8, true));
  r = testing::RunCommand(App("eval") + " --run " + (dir / "latent").string() + " --flight " + (dir / "short.h5").string() +
                          " --out " + (dir / "bad").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("is not a frame of"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// A real template run, and a copy with one false loop closure planted in its frame log: the frame
// farthest from the start closing on the start's experience. lslam-eval must count it as false
// and flag the map in report.md; the dead-reckoning row must beat raw odometry with its resets.
TEST(MapEvaluationTest, FlagsAPlantedFalseLoopClosure) {
  const fs::path dir = testing::TestDir("eval-planted");
  const std::string flight = (dir / "tiny.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " + flight + " --out " +
                          (dir / "honest").string());
  ASSERT_EQ(r.status, 0) << r.output;
  fs::copy(dir / "honest", dir / "planted");
  const FlightReader f(flight);
  const auto& gt = f.tracks().groundtruth;
  int far = 0;
  for (int i = 0; i < gt.rows(); ++i) {
    if (std::hypot(gt(i, 0) - gt(0, 0), gt(i, 1) - gt(0, 1)) > std::hypot(gt(far, 0) - gt(0, 0), gt(far, 1) - gt(0, 1))) far = i;
  }
  ASSERT_GT(std::hypot(gt(far, 0) - gt(0, 0), gt(far, 1) - gt(0, 1)), 5.0);
  {
    std::ifstream in(dir / "honest" / "frames.jsonl");
    std::ofstream out(dir / "planted" / "frames.jsonl");
    for (std::string line; std::getline(in, line);) {
      Json row = Json::parse(line);
      if (row["frame"] == far) row["experience"] = 0, row["loop_closure"] = true, row["new_experience"] = false;
      out << row.dump() << "\n";
    }
  }
  // A changed file no longer matches its summary: the folder is refused as a whole ...
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "planted").string() + " --flight " + flight +
                          " --out " + (dir / "refused").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find((dir / "planted" / "frames.jsonl").string() + ": is not the file summary.json lists"),
            std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "refused" / "report.json"));
  // ... so the planted log gets the summary it would have had.
  {
    Json summary = Json::parse(std::ifstream(dir / "planted" / "summary.json"));
    summary["files"] = RunManifest(dir / "planted", {"config.json", "map.json", "map.png", "frames.jsonl", "trajectory.csv"});
    std::ofstream(dir / "planted" / "summary.json") << summary.dump(2);
  }
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "honest").string() + " --run " +
                          (dir / "planted").string() + " --flight " + flight + " --out " + (dir / "report").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "report" / "report.json");
  const Json report = Json::parse(in);
  const Json& honest = report["runs"][0];
  const Json& planted = report["runs"][1];
  EXPECT_EQ(planted["accepted_closures"]["false"].get<int>(), honest["accepted_closures"]["false"].get<int>() + 1);
  bool listed = false;
  for (const auto& c : planted["accepted_closures"]["list"]) {
    listed = listed || (c["frame"] == far && c["verdict"] == "false" && c["groundtruth_distance_m"].get<double>() > 5.0);
  }
  EXPECT_TRUE(listed) << planted["accepted_closures"].dump();
  EXPECT_LT(honest["dead_reckoning_error_m"]["rms"].get<double>(), honest["odometry_error_m"]["rms"].get<double>());
  std::ifstream md_in(dir / "report" / "report.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| planted **(false loop closure)** |"), std::string::npos) << md;
  EXPECT_NE(md.find("| dead reckoning ("), std::string::npos) << md;
}

}  // namespace
}  // namespace lslam
