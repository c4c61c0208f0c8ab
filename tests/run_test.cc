// lslam-run end to end on a real synthetic lab-test flight (resetting odometry, look-alike
// aisles) with the shipped model: the map closes the loops and beats raw odometry, in both
// view-cell modes; bad models and mismatched inputs give one clear message.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <set>

#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "flight_fixtures.h"
#include "latentslam/util/png_file.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

Json ReadJson(const fs::path& p) {
  std::ifstream in(p);
  return Json::parse(in);
}

class RunTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::TestDir("run-labtest"));
    synth_ = testing::RunCommand(App("synth") + " --preset lab-test --log-level warn --out " +
                                 (*dir_ / "lab-test.h5").string());
  }
  // A failed set-up must fail the tests, not skip them.
  void SetUp() override { ASSERT_EQ(synth_.status, 0) << synth_.output; }
  static void TearDownTestSuite() { delete dir_; }
  static Json Map(const std::string& kind, const std::string& extra = "") {
    const fs::path out = *dir_ / kind;
    const auto r = testing::RunCommand(App("run") + " --log-level warn --view-cells " + kind + " --flight " +
                                       (*dir_ / "lab-test.h5").string() + " --out " + out.string() + extra);
    EXPECT_EQ(r.status, 0) << r.output;
    for (const char* f : {"map.json", "trajectory.csv", "frames.jsonl", "summary.json", "map.png", "config.json"}) {
      EXPECT_TRUE(fs::exists(out / f)) << kind << ": " << f;
    }
    return ReadJson(out / "summary.json");
  }
  static fs::path* dir_;
  static testing::CommandResult synth_;
};
fs::path* RunTest::dir_ = nullptr;
testing::CommandResult RunTest::synth_;

void ExpectLoopsClosed(const Json& s, const char* kind) {
  const double map_rms = s["map_error_m"]["rms"], odo_rms = s["odometry_error_m"]["rms"];
  EXPECT_GT(s["loop_closures"].get<int>(), 0) << kind;
  EXPECT_LT(map_rms, 0.6 * odo_rms) << kind << ": map rms " << map_rms << " m vs odometry " << odo_rms << " m";
  EXPECT_GT(s["odometry_resets"].get<int>(), 0) << kind << ": the flight's odometry resets were detected";
  EXPECT_EQ(s["frames"], 1500);
}

TEST_F(RunTest, LatentViewCellsCloseTheLoops) {
  const Json s = Map("latent");
  ExpectLoopsClosed(s, "latent");
  // frames.jsonl: a row per frame with the documented keys.
  std::ifstream in(*dir_ / "latent" / "frames.jsonl");
  int rows = 0;
  for (std::string line; std::getline(in, line); ++rows) {
    const Json row = Json::parse(line);
    for (const char* k :
         {"frame", "view_cell", "new_cell", "best_cell", "distance", "experience", "loop_closure", "ms"}) {
      ASSERT_TRUE(row.contains(k)) << k;
    }
  }
  EXPECT_EQ(rows, 1500);
  const Json map = ReadJson(*dir_ / "latent" / "map.json");
  // As long as the shipped model's latent (its training config, beside it).
  EXPECT_EQ(map["view_cells"]["descriptor_size"],
            ReadJson(fs::path(LSLAM_SOURCE_DIR) / "data/models/lab/config.json")["model"]["latent_size"]);
  EXPECT_EQ(map["view_cells"]["cells"].size(), s["view_cells"].get<size_t>());
  EXPECT_EQ(map["experiences"].size(), s["experiences"].get<size_t>());
}

// Pixel templates with RatSLAM's own, ungated experience map (with the default odometry gate the
// template baseline maps worse: docs/RESULTS.md).
TEST_F(RunTest, TemplateViewCellsCloseTheLoops) {
  ExpectLoopsClosed(Map("template", " --set experience_map.closure_gate_m=0"), "template");
}

// Mapping the first 800 frames, then continuing from that map.json with the rest: the second run
// finds its way back onto the saved experiences when it reaches places the first one mapped.
// Every frame is a view here (no uncertainty limit, which the defaults have): the test is about
// relocalising, and with the limit fewer frames match at all (99 frames of the second run on
// saved experiences instead of 183, measured).
TEST_F(RunTest, LoadMapRelocalisesInTheSavedMap) {
  const std::string flight =
      " --log-level warn --set view_cells.latent_max_uncertainty=0 --flight " + (*dir_ / "lab-test.h5").string();
  auto r = testing::RunCommand(App("run") + flight + " --max-frames 800 --out " + (*dir_ / "first").string());
  ASSERT_EQ(r.status, 0) << r.output;
  r = testing::RunCommand(App("run") + flight + " --first-frame 800 --load-map " + (*dir_ / "first/map.json").string() +
                          " --out " + (*dir_ / "second").string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Json first = ReadJson(*dir_ / "first/summary.json"), second = ReadJson(*dir_ / "second/summary.json");
  const int saved = first["experiences"];
  EXPECT_GT(second["experiences"].get<int>(), saved);
  std::ifstream in(*dir_ / "second/frames.jsonl");
  int on_saved = 0, rows = 0, first_frame = -1;
  for (std::string line; std::getline(in, line); ++rows) {
    const Json row = Json::parse(line);
    if (rows == 0) first_frame = row["frame"];
    if (row["experience"].get<int>() < saved) ++on_saved;
  }
  EXPECT_EQ(rows, 700);
  EXPECT_EQ(first_frame, 800);
  EXPECT_GT(on_saved, 100) << "frames of the second run on experiences of the saved map";
  // A map of the other view-cell kind is refused, naming the file and the field.
  r = testing::RunCommand(App("run") + flight + " --view-cells template --load-map " +
                          (*dir_ / "first/map.json").string() + " --out " + (*dir_ / "third").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("map.json: view_cells.kind: the map has latent view cells"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(*dir_ / "third"));
}

TEST(RunErrorsTest, BadModelAndMismatchedActionsExit3) {
  const fs::path dir = testing::TestDir("run-errors");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(5, 8, 8, true));
  std::ofstream(dir / "model.pt") << "not a model";
  auto r = testing::RunCommand(App("run") + " --flight " + (dir / "f.h5").string() + " --model " +
                               (dir / "model.pt").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find((dir / "model.pt").string() + ": not a TorchScript model"), std::string::npos) << r.output;
  // A flight with three action columns against the shipped four-action model.
  auto sample = testing::MakeSampleFlight(5, 8, 8, true);
  sample.tracks.action_names = {"yaw", "pitch", "thrust"};
  sample.tracks.actions.conservativeResize(5, 3);
  testing::WriteSampleFlight(dir / "three.h5", sample);
  r = testing::RunCommand(App("run") + " --flight " + (dir / "three.h5").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("gives 3 actions per frame but the model"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
}

// Four frames in an image folder, the third one damaged: the run is refused midway (exit 3).
fs::path ImagesWithADamagedThird(const fs::path& dir) {
  fs::create_directories(dir);
  for (int i = 0; i < 4; ++i) {
    cv::Mat bgr(120, 160, CV_8UC3);
    cv::randu(bgr, cv::Scalar::all(0), cv::Scalar::all(255));
    WritePngAtomically(dir / ("f" + std::to_string(i) + ".png"), bgr);
  }
  std::ofstream(dir / "f2.png", std::ios::trunc) << "not a png";
  return dir;
}

std::string Contents(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// --out into a folder of the user's own is refused before anything is written (issue 25); a run
// refused midway removes the folder it created, and leaves a finished run in its folder whole.
TEST(RunErrorsTest, OutputFoldersAreNotTakenOverOrLeftHalfDone) {
  const fs::path dir = testing::TestDir("run-out-folders");
  testing::WriteSampleFlight(dir / "f.h5", testing::MakeSampleFlight(20, 32, 32, true));
  const std::string run =
      App("run") + " --log-level warn --view-cells template --flight " + (dir / "f.h5").string() + " --out ";
  const fs::path mine = dir / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "summary.json") << R"({"my": "results"})";
  std::ofstream(mine / "config.json") << R"({"my": "settings"})";
  auto r = testing::RunCommand(run + mine.string());
  EXPECT_EQ(r.status, 2) << r.output;
  testing::ExpectOneLineWith(
      r.output.substr(0, r.output.find_last_not_of('\n') + 1),
      {"lslam-run: error: --out " + mine.string() + ": summary.json is not an lslam-run summary"});
  EXPECT_EQ(Contents(mine / "summary.json"), R"({"my": "results"})");
  EXPECT_EQ(Contents(mine / "config.json"), R"({"my": "settings"})");
  std::ofstream(dir / "notes.txt") << "mine";
  r = testing::RunCommand(run + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("which lslam-run does not write: not an lslam-run output folder"), std::string::npos)
      << r.output;

  // A finished run, then a run into its folder refused at its third frame: the finished run stays.
  const fs::path finished = dir / "finished";
  r = testing::RunCommand(run + finished.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string summary = Contents(finished / "summary.json");
  const std::string images = App("run") + " --log-level warn --view-cells template --save-every 0 --images " +
                             ImagesWithADamagedThird(dir / "images").string() + " --out ";
  r = testing::RunCommand(images + finished.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("f2.png: image: cannot be decoded"), std::string::npos) << r.output;
  EXPECT_EQ(Contents(finished / "summary.json"), summary);
  EXPECT_NE(Contents(finished / "summary.json"), "");
  // Into a new folder: nothing is left, not even the folder.
  r = testing::RunCommand(images + (dir / "new" / "run").string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_FALSE(fs::exists(dir / "new"));
}

}  // namespace
}  // namespace lslam

namespace lslam {
namespace {

// The real drone clip (../shared), from the video with the RGB panel's crop: it runs end to end
// and the blank wall the drone turns in front of stays a handful of places.
TEST(RunVideoTest, RealDroneClipFromVideo) {
  const fs::path clip = fs::path(LSLAM_SOURCE_DIR) / "../shared/data/real/drone-clip/dataset_drone.mp4";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " is absent (the shared data sits beside the checkout in CI)";
  const fs::path out = testing::TestDir("run-clip") / "out";
  const auto r = testing::RunCommand(App("run") + " --log-level warn --video " + clip.string() +
                                     " --crop 160,174,291,218 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Json s = ReadJson(out / "summary.json");
  EXPECT_EQ(s["frames"], 152);
  std::ifstream in(out / "frames.jsonl");
  std::vector<int> cells;
  for (std::string line; std::getline(in, line);) cells.push_back(Json::parse(line)["view_cell"]);
  ASSERT_EQ(cells.size(), 152u);
  const std::set<int> wall(cells.begin() + 66, cells.begin() + 84);  // frames 66-84 face the wall
  EXPECT_LE(wall.size(), 9u) << "18 frames of blank wall";
  EXPECT_LT(s["view_cells"].get<int>(), 152);
}

// The clip cut in half (an interrupted copy): FFmpeg finds no index ("moov atom not found") and
// says so on stderr unless told not to; the user must see our one line only.
TEST(RunVideoTest, TruncatedVideoIsOneErrorLine) {
  const fs::path clip = fs::path(LSLAM_SOURCE_DIR) / "../shared/data/real/drone-clip/dataset_drone.mp4";
  if (!fs::exists(clip)) GTEST_SKIP() << clip << " is absent (the shared data sits beside the checkout in CI)";
  const fs::path dir = testing::TestDir("run-clip-cut");
  fs::copy_file(clip, dir / "cut.mp4");
  fs::resize_file(dir / "cut.mp4", fs::file_size(clip) / 2);
  const auto r = testing::RunCommand(App("run") + " --log-level warn --video " + (dir / "cut.mp4").string() +
                                     " --out " + (dir / "out").string());
  EXPECT_EQ(r.status, 3) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"lslam-run: error: " + (dir / "cut.mp4").string() + ": video: cannot be opened"});
  EXPECT_FALSE(fs::exists(dir / "out"));
}

}  // namespace
}  // namespace lslam
