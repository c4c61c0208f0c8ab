// lslam-eval on real tiny runs: the side-by-side report, and runs that do not fit the flight.
#include "latentslam/eval/map_evaluation.h"

#include <gtest/gtest.h>

#include <fstream>

#include "flight_fixtures.h"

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

}  // namespace
}  // namespace lslam
