// lslam-eval on real tiny runs: the side-by-side report, and runs that do not fit the flight.
#include "latentslam/eval/map_evaluation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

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
  for (const char* f : {"report.md", "pr_curves.png", "maps/latent.png", "maps/template.png", "maps/latent.html",
                        "maps/template.html", "config.json"}) {
    EXPECT_TRUE(fs::exists(dir / "report" / f)) << f;
  }
  // The same run against a flight it did not map (fewer frames) is refused.
  testing::WriteSampleFlight(dir / "short.h5", testing::MakeSampleFlight(50, 8, 8, true));
  r = testing::RunCommand(App("eval") + " --run " + (dir / "latent").string() + " --flight " +
                          (dir / "short.h5").string() + " --out " + (dir / "bad").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("another flight"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

// Frames with no view (the latent view cells' uncertainty limit, issue 26 item 5): summary.json,
// the run's last log line and lslam-eval's report.json and report.md count exactly the rows of
// frames.jsonl with view_cell -1. On this 60-frame tiny flight a limit of 0.1 refuses some frames
// (29, measured), 1e-6 every frame but the first (always a view), 0 none; template cells have no
// limit.
TEST(MapEvaluationTest, FramesWithoutViewAreCountedAsFramesJsonlRecordsThem) {
  const fs::path dir = testing::TestDir("eval-no-view");
  const std::string flight = (dir / "tiny.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset tiny --set frames=60 --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  struct Case {
    std::string name, args, why;
  };
  const std::vector<Case> cases = {
      {"some", "--set view_cells.latent_max_uncertainty=0.1", "(uncertainty above the limit 0.1)"},
      {"all", "--set view_cells.latent_max_uncertainty=0.000001", "(uncertainty above the limit 1e-06)"},
      {"none", "--set view_cells.latent_max_uncertainty=0", "(no uncertainty limit)"},
      {"template", "--view-cells template", "(template view cells: no uncertainty limit)"}};
  std::string eval = App("eval") + " --log-level warn --flight " + flight + " --out " + (dir / "report").string();
  std::vector<int> logged;  // per case: the rows of frames.jsonl with no view
  for (const Case& c : cases) {
    r = testing::RunCommand(App("run") + " " + c.args + " --flight " + flight + " --out " + (dir / c.name).string());
    ASSERT_EQ(r.status, 0) << r.output;
    eval += " --run " + (dir / c.name).string();
    std::ifstream log(dir / c.name / "frames.jsonl");
    int rows = 0, without = 0;
    for (std::string line; std::getline(log, line); ++rows) without += Json::parse(line)["view_cell"] == -1;
    ASSERT_EQ(rows, 60) << c.name;
    logged.push_back(without);
    std::ifstream in(dir / c.name / "summary.json");
    const Json summary = Json::parse(in);
    EXPECT_EQ(summary["frames"], 60) << c.name;
    EXPECT_EQ(summary["frames_without_view"], without) << c.name;
    EXPECT_NE(r.output.find(" loop closures; " + std::to_string(without) + " of 60 frames had no view " + c.why),
              std::string::npos)
        << r.output;
  }
  EXPECT_GT(logged[0], 0) << "a limit of 0.1 refuses some frames";
  EXPECT_LT(logged[0], 59) << "a limit of 0.1 refuses some frames, not all";
  EXPECT_EQ(logged[1], 59) << "every frame but the first";
  EXPECT_EQ(logged[2], 0);
  EXPECT_EQ(logged[3], 0);
  r = testing::RunCommand(eval);
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "report" / "report.json");
  const Json report = Json::parse(in);
  ASSERT_EQ(report["runs"].size(), cases.size());
  std::ifstream md_in(dir / "report" / "report.md");
  const std::string md((std::istreambuf_iterator<char>(md_in)), std::istreambuf_iterator<char>());
  EXPECT_NE(md.find("| frames without view |"), std::string::npos) << md;
  for (size_t k = 0; k < cases.size(); ++k) {
    const Json& run = report["runs"][k];
    EXPECT_EQ(run["name"], cases[k].name);
    EXPECT_EQ(run["frames_without_view"], logged[k]) << cases[k].name;
    EXPECT_DOUBLE_EQ(run["frames_without_view_fraction"].get<double>(), logged[k] / 60.0) << cases[k].name;
    char cell[64];
    std::snprintf(cell, sizeof cell, " | %d of 60 (%.1f %%) | ", logged[k], 100.0 * logged[k] / 60.0);
    const size_t at = md.find("\n| " + cases[k].name + " | ");
    ASSERT_NE(at, std::string::npos) << md;
    const std::string row = md.substr(at + 1, md.find('\n', at + 1) - at - 1);
    EXPECT_NE(row.find(cell), std::string::npos) << cell << " not in: " << row;
  }
}

// Two 40-frame flights of the same preset, other seeds: the same length, so only the flight's
// identity in summary.json (its tracks' checksum) tells them apart.
TEST(MapEvaluationTest, ARunOfAnotherFlightIsRefused) {
  const fs::path dir = testing::TestDir("eval-other-flight");
  for (const char* seed : {"1", "2"}) {
    const auto r = testing::RunCommand(App("synth") + " --preset tiny --set frames=40 --log-level warn --seed " + seed +
                                       " --out " + (dir / (std::string("f") + seed + ".h5")).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const std::string f1 = (dir / "f1.h5").string(), f2 = (dir / "f2.h5").string();
  auto r = testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " + f1 + " --out " +
                               (dir / "run").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Json flight = Json::parse(std::ifstream(dir / "run" / "summary.json"))["flight"];
  EXPECT_EQ(flight["path"], f1);
  EXPECT_EQ(flight["frames"], 40);
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "run").string() + " --flight " + f2 +
                          " --out " + (dir / "report").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(
      r.output.substr(0, r.output.find_last_not_of('\n') + 1),
      {"lslam-eval: error: " + (dir / "run" / "summary.json").string() + ": flight: the run mapped " + f1 +
           " (tracks fnv1a64 " + flight["tracks_fnv1a64"].get<std::string>() + "), not " + f2,
       "another flight"});
  EXPECT_FALSE(fs::exists(dir / "report"));
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "run").string() + " --flight " + f1 +
                          " --out " + (dir / "report").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

// A run that continued a saved map (--load-map) is evaluated: its cells and experiences from the
// saved map are known from summary.json; matches onto them are counted apart, not scored.
TEST(MapEvaluationTest, ARunThatContinuedALoadedMapIsEvaluated) {
  const fs::path dir = testing::TestDir("eval-loaded");
  const std::string flight = (dir / "tiny.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string run = App("run") + " --log-level warn --view-cells template --flight " + flight;
  r = testing::RunCommand(run + " --max-frames 150 --out " + (dir / "first").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(run + " --first-frame 150 --load-map " + (dir / "first" / "map.json").string() + " --out " +
                          (dir / "second").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Json first = Json::parse(std::ifstream(dir / "first" / "summary.json"));
  const Json loaded = Json::parse(std::ifstream(dir / "second" / "summary.json"))["loaded_map"];
  EXPECT_EQ(loaded["view_cells"], first["view_cells"]);
  EXPECT_EQ(loaded["experiences"], first["experiences"]);
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "second").string() + " --flight " + flight +
                          " --out " + (dir / "report").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Json e = Json::parse(std::ifstream(dir / "report" / "report.json"))["runs"][0];
  EXPECT_EQ(e["frames"], 150);
  EXPECT_GT(e["loaded_map_matches"].get<int>(), 0) << "the second lap sees the first lap's places";
  // Without knowing what it loaded, its frame log cannot be read: an error naming the file and line.
  fs::copy(dir / "second", dir / "unloaded");
  {
    Json summary = Json::parse(std::ifstream(dir / "unloaded" / "summary.json"));
    summary["loaded_map"]["view_cells"] = 0;
    std::ofstream(dir / "unloaded" / "summary.json") << summary.dump(2);
  }
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "unloaded").string() + " --flight " +
                          flight + " --out " + (dir / "report-unloaded").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"lslam-eval: error: " + (dir / "unloaded" / "frames.jsonl").string() + ": line 1: "});
  // A map with an absurd value is refused by lslam-run, naming the file and the field.
  Json map = Json::parse(std::ifstream(dir / "first" / "map.json"));
  map["experiences"][0]["pose_cell"] = {1e300, 1e300, 1e300};
  std::ofstream(dir / "absurd.json") << map.dump();
  r = testing::RunCommand(run + " --first-frame 150 --load-map " + (dir / "absurd.json").string() + " --out " +
                          (dir / "third").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"lslam-run: error: " + (dir / "absurd.json").string() +
                              ": experiences[0]: pose_cell: 1e+300 is outside the grid [0, 21)"});
  EXPECT_FALSE(fs::exists(dir / "third"));
  r = testing::RunCommand(run + " --set pose_cells.dim_xy=30 --first-frame 150 --load-map " +
                          (dir / "first" / "map.json").string() + " --out " + (dir / "third").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("map.json: parameters.pose_cells: the map's pose-cell grid is 21 x 21 x 36"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "third"));
}

// The report is all or nothing: when pr_curves.png cannot be written (a folder of that name is in
// the way), neither report.json nor report.md is left; and --out may not be a run folder.
TEST(MapEvaluationTest, TheReportIsAllOrNothingAndNeverInARunFolder) {
  const fs::path dir = testing::TestDir("eval-outputs");
  const std::string flight = (dir / "tiny.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset tiny --set frames=40 --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path run = dir / "run";
  r = testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " + flight + " --out " +
                          run.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string eval = App("eval") + " --log-level warn --run " + run.string() + " --flight " + flight + " --out ";
  fs::create_directories(dir / "report" / "pr_curves.png");
  r = testing::RunCommand(eval + (dir / "report").string());
  EXPECT_EQ(r.status, 1) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"lslam-eval: error: " + (dir / "report" / "pr_curves.png").string() + ": is a folder"});
  for (const char* f : {"report.json", "report.md", "config.json", "maps"})
    EXPECT_FALSE(fs::exists(dir / "report" / f)) << f;
  const std::string config =
      std::string(std::istreambuf_iterator<char>(std::ifstream(run / "config.json").rdbuf()), {});
  for (const fs::path& out : {run, dir / "." / "run"}) {
    r = testing::RunCommand(eval + out.string());
    EXPECT_EQ(r.status, 2) << r.output;
    testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                               {"lslam-eval: error: --out " + out.string() + ": is the --run folder", "config.json"});
  }
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(std::ifstream(run / "config.json").rdbuf()), {}), config);
  EXPECT_NO_THROW(CheckRunFolder(run));
  r = testing::RunCommand(eval + (run / "map.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--out " + (run / "map.json").string() + ": not a folder"), std::string::npos) << r.output;
  // A folder with someone else's config.json (a training folder, a killed run) is not taken over.
  fs::create_directories(dir / "training");
  std::ofstream(dir / "training" / "config.json") << "{\"train\": {}}";
  r = testing::RunCommand(eval + (dir / "training").string());
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"--out " + (dir / "training").string() + ": holds a config.json that is not a report's"});
  EXPECT_FALSE(fs::exists(dir / "training" / "report.json"));
  // Two runs in folders of one name get a row and a map each; a report folder is written over.
  fs::create_directories(dir / "b");
  fs::copy(run, dir / "b" / "run", fs::copy_options::recursive);
  for (int pass = 0; pass < 2; ++pass) {
    r = testing::RunCommand(App("eval") + " --log-level warn --run " + run.string() + " --run " +
                            (dir / "b" / "run").string() + " --flight " + flight + " --out " + (dir / "two").string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  EXPECT_TRUE(fs::exists(dir / "two" / "maps" / "run.png"));
  EXPECT_TRUE(fs::exists(dir / "two" / "maps" / "run (2).png"));
  std::ifstream report(dir / "two" / "report.json");
  const auto j = nlohmann::json::parse(report);
  ASSERT_EQ(j["runs"].size(), 2u);
  EXPECT_EQ(j["runs"][1]["name"], "run (2)");
}

// The standard-format exports of a real run with loop closures (lab-test, latent view cells): an evaluator written
// apart from lslam-eval (tests/python/ape2d.py, numpy) gets the same map error from trajectory_map.tum and
// groundtruth.tum; the KITTI files and the g2o graph have a line per frame, experience and link.
TEST(MapEvaluationTest, TheTumExportGivesAnIndependentEvaluatorTheSameMapError) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "Debian's python3 with numpy not found";
  const fs::path dir = testing::TestDir("eval-tum");
  const std::string flight = (dir / "lab-test.h5").string();
  auto r = testing::RunCommand(App("synth") + " --preset lab-test --log-level warn --out " + flight);
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path run = dir / "latent";
  r = testing::RunCommand(App("run") + " --log-level warn --flight " + flight + " --out " + run.string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + run.string() + " --flight " + flight + " --out " +
                          (dir / "report").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream in(dir / "report" / "report.json");
  const Json report = Json::parse(in);
  const auto& e = report["runs"][0];
  ASSERT_GT(e["counts"]["loop_closures"].get<int>(), 0) << "a map that differs from its odometry";
  const auto ape = [&](const std::string& estimate, const std::string& kind = "rigid") {
    const auto a =
        testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/ape2d.py " + (run / estimate).string() +
                            " " + (run / "groundtruth.tum").string() + " " + kind);
    EXPECT_EQ(a.status, 0) << a.output;
    double rms = NAN, max = NAN;
    std::istringstream(a.output) >> rms >> max;
    return std::pair{rms, max};
  };
  const auto [rms, max] = ape("trajectory_map.tum");
  const double expected = e["map_error_m"]["rms"];
  EXPECT_NEAR(rms, expected, 1e-5 + 1e-5 * expected);
  EXPECT_NEAR(max, e["map_error_m"]["max"].get<double>(), 1e-5);
  EXPECT_NEAR(ape("odometry.tum").first, e["odometry_error_m"]["rms"].get<double>(), 1e-5);
  // The shape (the best similarity, whatever the alignment) from the same file, independently.
  const double shape = e["shape_error_m"]["map"];
  EXPECT_NEAR(ape("trajectory_map.tum", "similarity").first, shape, 1e-5 + 1e-5 * shape);
  EXPECT_LE(shape, expected) << "a similarity fits at least as well as a rigid motion";
  EXPECT_NE(ape("trajectory_online.tum").first, rms) << "online estimates are not the final map's";
  const auto lines = [&](const std::string& file, const std::string& prefix) {
    std::ifstream f(run / file);
    int n = 0;
    for (std::string line; std::getline(f, line);) n += line.rfind(prefix, 0) == 0 ? 1 : 0;
    return n;
  };
  EXPECT_EQ(lines("trajectory_map.kitti", ""), 1500);
  EXPECT_EQ(lines("groundtruth.kitti", ""), 1500);
  EXPECT_EQ(lines("trajectory_map.tum", "#"), 1);
  std::ifstream sin(run / "summary.json");
  const Json summary = Json::parse(sin);
  EXPECT_EQ(lines("map.g2o", "VERTEX_SE2 "), summary["experiences"].get<int>());
  EXPECT_EQ(lines("map.g2o", "EDGE_SE2 "), summary["links"].get<int>());
  // Every experience of this run is a node, made where the frame that made it was.
  EXPECT_EQ(e["node_error_m"]["nodes"].get<int>(), summary["experiences"].get<int>());
  EXPECT_GT(e["node_error_m"]["rms"].get<double>(), 0.0);
  EXPECT_LE(e["node_error_m"]["rms"].get<double>(), e["node_error_m"]["max"].get<double>());
  const auto& offset = e["offset_m"];
  EXPECT_LE(offset["p50"].get<double>(), offset["p95"].get<double>());
  EXPECT_LE(offset["p95"].get<double>(), offset["max"].get<double>());
  EXPECT_GT(offset["max"].get<double>(), 0.0);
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
    if (std::hypot(gt(i, 0) - gt(0, 0), gt(i, 1) - gt(0, 1)) > std::hypot(gt(far, 0) - gt(0, 0), gt(far, 1) - gt(0, 1)))
      far = i;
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
  r = testing::RunCommand(App("eval") + " --log-level warn --run " + (dir / "planted").string() + " --flight " +
                          flight + " --out " + (dir / "refused").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find((dir / "planted" / "frames.jsonl").string() + ": is not the file summary.json lists"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "refused" / "report.json"));
  // ... so the planted log gets the summary it would have had.
  {
    Json summary = Json::parse(std::ifstream(dir / "planted" / "summary.json"));
    summary["files"] =
        RunManifest(dir / "planted", {"config.json", "map.json", "map.png", "frames.jsonl", "trajectory.csv"});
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
    listed =
        listed || (c["frame"] == far && c["verdict"] == "false" && c["groundtruth_distance_m"].get<double>() > 5.0);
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

namespace lslam {
namespace {

// Issue 27: on TUM's import (odometry = ground truth) the report said the map was 3.6e17 times
// dead reckoning. With dead reckoning on the ground truth there is no ratio, in JSON or table.
TEST(MapEvaluationTest, NoRatioToADeadReckoningThatIsTheGroundTruth) {
  MapEvaluation e;
  e.map_rms = 0.5;
  e.dead_reckoning_rms = 3.4e-17;
  e.summary = nlohmann::json::object();  // a run summary.json, empty
  EXPECT_FALSE(e.RatioToDeadReckoning());
  EXPECT_TRUE(e.ToJson()["map_rms_vs_dead_reckoning"].is_null());
  e.dead_reckoning_rms = 2.0;
  ASSERT_TRUE(e.RatioToDeadReckoning());
  EXPECT_DOUBLE_EQ(*e.RatioToDeadReckoning(), 0.25);
  EXPECT_DOUBLE_EQ(e.ToJson()["map_rms_vs_dead_reckoning"].get<double>(), 0.25);
}

}  // namespace
}  // namespace lslam
