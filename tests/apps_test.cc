// The apps as a user meets them: --help, exit codes, one-line error messages, --check.
#include <gtest/gtest.h>

#include <fstream>

#include <nlohmann/json.hpp>

#include "flight_fixtures.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/png_file.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

class AppsTest : public ::testing::TestWithParam<std::string> {};

TEST_P(AppsTest, HelpDescribesCommonFlags) {
  const auto r = testing::RunCommand(App(GetParam()) + " --help");
  EXPECT_EQ(r.status, 0) << r.output;
  for (const char* flag : {"--config", "--set", "--threads", "--log-level", "--check"}) {
    EXPECT_NE(r.output.find(flag), std::string::npos) << flag << " missing in\n" << r.output;
  }
}

TEST_P(AppsTest, UsageAndConfigErrorsExit2) {
  const fs::path dir = testing::TestDir("apps-config-" + GetParam());
  std::string app = App(GetParam());
  if (GetParam() == "train" || GetParam() == "run") {  // these need their input first
    testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(4, 4, 4, false));
    app += (GetParam() == "train" ? " --data " : " --flight ") + (dir / "f.h5").string();
  }
  auto r = testing::RunCommand(app + " --no-such-flag");
  EXPECT_EQ(r.status, 2) << r.output;
  // No 100,000-thread pool: the thread count has a range, checked before anything runs.
  r = testing::RunCommand(app + " --check --threads 100000");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--threads"), std::string::npos) << r.output;
  r = testing::RunCommand(app + " --check --set no.such.key=1");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("error: --set no.such.key=1: no: unknown key"), std::string::npos) << r.output;
  std::ofstream(dir / "bad.json") << "{\"oops\": 1}";
  r = testing::RunCommand(app + " --check --config " + (dir / "bad.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((dir / "bad.json").string() + ": oops: unknown key"), std::string::npos) << r.output;
}

INSTANTIATE_TEST_SUITE_P(EveryApp, AppsTest, ::testing::Values("train", "run", "synth", "eval"));

TEST(AppsTest, TrainConfigTypeErrorNamesKeyPath) {
  const fs::path dir = testing::TestDir("apps-train-type");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(4, 4, 4, false));
  std::ofstream(dir / "c.json") << R"({"train": {"optimizer": {"lr": "fast"}}})";
  const auto r = testing::RunCommand(App("train") + " --check --data " + (dir / "f.h5").string() + " --config " +
                                     (dir / "c.json").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("train.optimizer.lr: expected number, got string"), std::string::npos) << r.output;
}

TEST(AppsTest, BadFlightExits3WithOneLine) {
  const fs::path dir = testing::TestDir("apps-bad-flight");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(5, 4, 4, true));
  testing::DeleteLink(dir / "f.h5", "/odometry/pose");
  for (const std::string& cmd :
       {App("train") + " --check --data ", App("run") + " --check --flight ", App("eval") + " --check --flight "}) {
    const auto r = testing::RunCommand(cmd + (dir / "f.h5").string());
    EXPECT_EQ(r.status, 3) << cmd << "\n" << r.output;
    EXPECT_NE(r.output.find("error: " + (dir / "f.h5").string() + ": /odometry/pose: missing dataset"),
              std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("HDF5-DIAG"), std::string::npos) << "HDF5 error stack leaked:\n" << r.output;
  }
}

// Issue 12's reproduction: one flipped byte in the format attribute of a tiny synthetic flight
// made HDF5 throw an H5::Exception (not a std::exception) and the app abort. It is one line
// naming the file now, exit 3, and nothing written.
TEST(AppsTest, DamagedHdf5MetadataExits3NamingTheFile) {
  const fs::path dir = testing::TestDir("apps-flipped-byte");
  const fs::path f = dir / "f.h5";
  auto r = testing::RunCommand(App("synth") + " --log-level warn --preset tiny --set frames=40 --seed 12 --out " +
                               f.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::fstream file(f, std::ios::in | std::ios::out | std::ios::binary);
  file.seekg(887);
  const char byte = char(file.get() ^ 0x04);
  file.seekp(887);
  file.put(byte);
  file.close();
  r = testing::RunCommand(App("run") + " --view-cells template --flight " + f.string() + " --out " +
                          (dir / "run").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("error: " + f.string() + ": "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("terminate called"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "run"));
}

TEST(AppsTest, CheckPrintsResolvedConfigAndWritesNothing) {
  const fs::path dir = testing::TestDir("apps-check");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(5, 4, 4, true));
  const auto r =
      testing::RunCommand(App("run") + " --log-level off --check --view-cells template --flight " +
                          (dir / "f.h5").string() + " --out " + (dir / "out").string() + " --set pose_cells.dim_xy=30");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output);
  EXPECT_EQ(j["view_cells"]["kind"], "template");
  EXPECT_EQ(j["pose_cells"]["dim_xy"], 30);
  EXPECT_EQ(j["experience_map"]["correction"], 0.5);
  EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST(AppsTest, TrainRejectsFlightWithWrongActionCount) {
  const fs::path dir = testing::TestDir("apps-actions");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(5, 4, 4, false));
  const auto r =
      testing::RunCommand(App("train") + " --check --set model.action_size=3 --data " + (dir / "f.h5").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("/action: has 4 columns but model.action_size is 3"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace lslam

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string Synth() { return std::string(LSLAM_APP_DIR) + "/lslam-synth"; }

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

TEST(SynthAppTest, SamePresetAndSeedGiveIdenticalFiles) {
  const fs::path dir = testing::TestDir("synth-same");
  for (const char* name : {"a.h5", "b.h5"}) {
    const auto r = testing::RunCommand(Synth() + " --preset tiny --log-level warn --out " + (dir / name).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const auto r = testing::RunCommand(Synth() + " --preset tiny --seed 12 --log-level warn --out " +
                                     (dir / "c.h5").string() + " --preview " + (dir / "preview").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string a = ReadBytes(dir / "a.h5");
  EXPECT_EQ(a, ReadBytes(dir / "b.h5"));
  EXPECT_NE(a, ReadBytes(dir / "c.h5"));  // another seed, another flight
  const FlightReader f(dir / "a.h5");
  EXPECT_EQ(f.size(), 300u);
  EXPECT_EQ(f.width(), 64);
  EXPECT_TRUE(f.tracks().has_groundtruth());
  EXPECT_EQ(f.tracks().groundtruth.cols(), 6);
  for (const char* png : {"contact_sheet.png", "route.png"}) {
    EXPECT_EQ(ReadBytes(dir / "preview" / png).substr(1, 3), "PNG") << png;
  }
}

TEST(SynthAppTest, BadRouteOrPresetExits2AndWritesNothing) {
  const fs::path dir = testing::TestDir("synth-bad");
  auto r = testing::RunCommand(Synth() + " --preset tiny --set 'route.waypoints=[[4.5,13.5],[4.5,40]]' --out " +
                               (dir / "f.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("route.waypoints[1]: (4.5, 40) is outside the 10 x 30 m hall"), std::string::npos)
      << r.output;
  r = testing::RunCommand(Synth() + " --preset nope --out " + (dir / "f.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--preset nope: unknown preset"), std::string::npos) << r.output;
  // A seed past 2^53 - 1 is refused, not clamped to another seed.
  r = testing::RunCommand(Synth() + " --preset tiny --seed 99999999999999999999 --out " + (dir / "f.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--seed"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(dir));
}

// Issue 25: every key in range, 2,000 racks of 1,000 bays and 12 levels took 35 s and 3.6 GB
// before the first frame. Refused from the config alone, at once, naming the keys and the budget.
TEST(SynthAppTest, AHallOverTheSceneBudgetExits2BeforeBuildingIt) {
  const fs::path dir = testing::TestDir("synth-huge-hall");
  nlohmann::json racks = nlohmann::json::array();
  for (int i = 0; i < 2000; ++i) {
    racks.push_back(
        {{"x", 0.1 + 0.5 * i}, {"y", 0.5}, {"length", 999}, {"depth", 0.2}, {"bays", 1000}, {"levels", 12}});
  }
  std::ofstream(dir / "hall.json") << nlohmann::json{
      {"scene", {{"width", 1000}, {"length", 1000}, {"racks", racks}, {"open_area", {{"y_max", 0.4}}}}},
      {"route", {{"waypoints", {{999.8, 10}, {999.8, 20}}}}}};
  const auto r =
      testing::RunCommand(Synth() + " --config " + (dir / "hall.json").string() + " --out " + (dir / "f.h5").string());
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.size() - 1),
                             {"error: " + (dir / "hall.json").string() +
                              ": scene.racks (their number, length, "
                              "bays and levels), scene.open_area: up to 340028040 boxes (2000 racks), more than "
                              "the scene's budget of 1000000 boxes"});
  EXPECT_FALSE(fs::exists(dir / "f.h5"));
}

std::string Lines(const std::string& output) { return output.substr(0, output.find_last_not_of('\n') + 1); }

// Issue 25: damaged images were decoded partly and mapped (exit 0), with libpng's or libjpeg's
// own line on stderr; a CSV value past a float's range became NaN poses. Each is one line now,
// exit 3, naming the file (and the line and column).
TEST(RunAppTest, DamagedImagesAndOdometryOutOfBoundsExit3InOneLine) {
  const fs::path dir = testing::TestDir("run-damaged-images");
  const std::string run = App("run") + " --log-level warn --view-cells template --images ";
  // PNGs (written by OpenCV), the second with one byte flipped in its pixels.
  const fs::path pngs = dir / "pngs";
  fs::create_directories(pngs);
  for (int i = 0; i < 3; ++i) {
    cv::Mat bgr(120, 160, CV_8UC3);
    cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
    WritePngAtomically(pngs / ("f" + std::to_string(i) + ".png"), bgr);
  }
  std::string png = ReadBytes(pngs / "f1.png");
  png[png.size() / 2] = static_cast<char>(png[png.size() / 2] ^ 0x01);
  std::ofstream(pngs / "f1.png", std::ios::binary | std::ios::trunc) << png;
  auto r = testing::RunCommand(run + pngs.string() + " --out " + (dir / "out-png").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_EQ(Lines(r.output).find("libpng"), std::string::npos) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: " + (pngs / "f1.png").string() +
                                               ": image: cannot be decoded: corrupt PNG: IDAT: "});
  // The PNGs whole, with odometry past a float's range.
  std::ofstream(pngs / "f1.png", std::ios::binary | std::ios::trunc) << ReadBytes(pngs / "f0.png");
  std::ofstream(dir / "odometry.csv") << "x,y,yaw\n0,0,0\n0.1,0,-1e39\n0.2,0,0\n";
  r = testing::RunCommand(run + pngs.string() + " --odometry " + (dir / "odometry.csv").string() + " --out " +
                          (dir / "out-csv").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: " + (dir / "odometry.csv").string() +
                                               ": line 3, column yaw: -1e39 is outside [-10000, 10000] rad"});

  // Real camera JPEGs, the second truncated to 70 %.
  const fs::path corridor = fs::path(testing::RealDataDir()) / "corridor" / "ref";
  LSLAM_SKIP_UNLESS_EXISTS(corridor);
  const fs::path jpgs = dir / "jpgs";
  fs::create_directories(jpgs);
  for (const char* name : {"0000000.jpg", "0000001.jpg", "0000002.jpg"}) fs::copy_file(corridor / name, jpgs / name);
  const std::string jpg = ReadBytes(jpgs / "0000001.jpg");
  std::ofstream(jpgs / "0000001.jpg", std::ios::binary | std::ios::trunc) << jpg.substr(0, jpg.size() * 7 / 10);
  r = testing::RunCommand(run + jpgs.string() + " --out " + (dir / "out-jpg").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: " + (jpgs / "0000001.jpg").string() +
                                               ": image: cannot be decoded: corrupt JPEG: Premature end of JPEG file"});
}

// Issue 25: CLI11's errors took two lines (the usage hint), --max-frames and --first-frame of
// 99999999999999999999 were taken, --set echoed a newline raw. One line each, exit 2.
TEST(RunAppTest, CommandLineErrorsAreOneLineAndFrameNumbersHaveARange) {
  const fs::path dir = testing::TestDir("run-command-line");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(4, 8, 8, false));
  const std::string run =
      App("run") + " --log-level off --check --view-cells template --flight " + (dir / "f.h5").string();
  auto r = testing::RunCommand(run + " --no-such-flag");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output),
                             {"lslam-run: error: ", "--no-such-flag", "(run lslam-run --help for usage)"});
  r = testing::RunCommand(run + " 'stray\nargument'");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"stray?argument", "(run lslam-run --help for usage)"});
  for (const std::string flag : {"--max-frames", "--first-frame"}) {
    for (const std::string n : {"99999999999999999999", "9007199254740992", "-1"}) {
      r = testing::RunCommand(run + " " + flag + " " + n);
      EXPECT_EQ(r.status, 2) << flag << " " << n << ": " << r.output;
      testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: " + flag, "(run lslam-run --help for usage)"});
    }
  }
  r = testing::RunCommand(run + " --max-frames 9007199254740991");
  EXPECT_EQ(r.status, 0) << r.output;
  // A first frame past the flight's end would map nothing (and replace a finished run with an
  // empty one): refused before any work; the flight's last frame is taken.
  r = testing::RunCommand(run + " --first-frame 4");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: --first-frame 4: past the end of", "(4 frames)"});
  r = testing::RunCommand(run + " --first-frame 3");
  EXPECT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(run + " --set 'pose_cells.dim_xy\n=3'");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output),
                             {"lslam-run: error: --set pose_cells.dim_xy?=3: pose_cells.dim_xy?: unknown key"});
  r = testing::RunCommand(run + " --set 'pose_cells.dim_xy=\xff'");
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output), {"lslam-run: error: --set pose_cells.dim_xy=?: not valid UTF-8"});
}

// Issue 25: 1024 x 1024 templates took 2.8 GB over 40 frames (map.json alone 816 MB). The
// template cells have a budget as a whole (a cell a frame at most), refused before the run.
TEST(RunAppTest, TemplateCellsOverTheirBudgetExit2NamingTheKeys) {
  const fs::path dir = testing::TestDir("run-template-budget");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(40, 8, 8, false));
  const std::string run = App("run") + " --log-level warn --view-cells template --flight " + (dir / "f.h5").string() +
                          " --set view_cells.template_width=1024 --set view_cells.template_height=1024";
  auto r = testing::RunCommand(run + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(Lines(r.output),
                             {"lslam-run: error: --set view_cells.template_width=1024, --set "
                              "view_cells.template_height=1024: view_cells.template_width, "
                              "view_cells.template_height: 1024 x 1024 values a template, up to 40 templates (one a "
                              "frame): 41943040 values, more than the template cells' budget of 16777216"});
  EXPECT_FALSE(fs::exists(dir / "out"));
  // Fewer frames fit; so do the default templates.
  r = testing::RunCommand(run + " --check --max-frames 16 > /dev/null");
  EXPECT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(run + " --check --max-frames 17");
  EXPECT_EQ(r.status, 2) << r.output;
  r = testing::RunCommand(App("run") + " --check --log-level off --view-cells template --flight " +
                          (dir / "f.h5").string());
  EXPECT_EQ(r.status, 0) << r.output;
}

// Issue 26: an image folder came out at 10 frames/s whatever its camera's rate.
TEST(RunAppTest, AnImageFolderTakesItsFrameRate) {
  const fs::path dir = testing::TestDir("run-images-fps");
  fs::create_directories(dir / "png");
  for (int i = 0; i < 4; ++i) {
    WritePngAtomically(dir / "png" / ("f" + std::to_string(i) + ".png"),
                       cv::Mat(48, 64, CV_8UC3, cv::Scalar(40 * i, 90, 200)));
  }
  const std::string run = App("run") + " --log-level warn --view-cells template --images " + (dir / "png").string();
  auto r = testing::RunCommand(run + " --fps 30 --out " + (dir / "out").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream csv(dir / "out" / "trajectory.csv");
  std::string line;
  std::getline(csv, line);  // header
  for (int i = 0; std::getline(csv, line); ++i) {
    const size_t comma = line.find(',');
    EXPECT_NEAR(std::stod(line.substr(comma + 1)), i / 30.0, 1e-6) << line;  // printed to 1 us
  }
  r = testing::RunCommand(run + " --fps 0 --out " + (dir / "zero").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--fps"), std::string::npos) << r.output;
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(4, 4, 4, false));
  r = testing::RunCommand(App("run") + " --fps 30 --flight " + (dir / "f.h5").string() + " --out " +
                          (dir / "flight").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--fps requires --images"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "zero"));
  EXPECT_FALSE(fs::exists(dir / "flight"));
}

// Issue 26: visual odometry could not be run on a flight (to test drift correction on a public
// dataset whose odometry is its ground truth). --motion visual drops the flight's odometry.
TEST(RunAppTest, VisualOdometryRunsOnAFlightWhenAskedFor) {
  const fs::path dir = testing::TestDir("run-motion-visual");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(12, 48, 64, true));
  const std::string run = App("run") + " --log-level warn --view-cells template --flight " + (dir / "f.h5").string();
  ASSERT_EQ(testing::RunCommand(run + " --out " + (dir / "source").string()).status, 0);
  const auto r = testing::RunCommand(run + " --motion visual --out " + (dir / "visual").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto summary = nlohmann::json::parse(std::ifstream(dir / "visual" / "summary.json"));
  EXPECT_NE(summary["source"].get<std::string>().find("its odometry not used (visual odometry)"), std::string::npos)
      << summary["source"];
  // trajectory.csv: frame, timestamp, map x, y, yaw, then odometry x, y, z, yaw: empty without it.
  const auto row = [&](const char* run_name, int frame) {
    std::ifstream csv(dir / run_name / "trajectory.csv");
    std::string line;
    for (int i = 0; i <= frame + 1; ++i) std::getline(csv, line);
    return line;
  };
  EXPECT_NE(row("visual", 5).find(",,,,"), std::string::npos) << row("visual", 5);
  EXPECT_EQ(row("source", 5).find(",,,,"), std::string::npos) << row("source", 5);
  const auto bad = testing::RunCommand(run + " --motion inertial --out " + (dir / "bad").string());
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--motion"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(dir / "bad"));
}

TEST(RunAppTest, AnEmptyCropIsAUsageError) {
  const fs::path dir = testing::TestDir("run-empty-crop");
  const auto r =
      testing::RunCommand(App("run") + " --images " + dir.string() + " --crop '' --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--crop : expected x,y,w,h"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace lslam
