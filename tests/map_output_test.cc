#include "latentslam/io/map_output.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <memory>
#include <vector>

#include <csignal>

#include <opencv2/imgcodecs.hpp>

#include "flight_fixtures.h"
#include "lab_fixture.h"
#include "latentslam/io/map_file.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/slam/frame_loop.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/source/flight_source.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/stop_signal.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

struct Mapped {
  SlamConfig config = [] {
    SlamConfig c;
    c.view_cells.kind = ViewCellKind::kTemplate;
    return c;
  }();
  SlamRuntime runtime{config, std::make_unique<TemplateViewCells>(config.view_cells.templates)};
};

// Maps `frames` frames of the tiny lab flight into `out`; finishes unless told not to. Without
// `groundtruth` the frames are recorded without theirs (no groundtruth.tum / .kitti).
nlohmann::json MapInto(Mapped& m, const fs::path& out, bool finish, bool groundtruth = true) {
  MapOutput output(out, {{"view_cells", {{"kind", "template"}}}});
  FrameLoop loop(m.runtime, m.config.visual_odometry);
  auto source = OpenFlightSource(testing::TinyLabFlight().string());
  RunFrameLoop(*source, loop, {}, [&](const Frame& f, const FrameResult& r) {
    FrameRecord rec{f.index, f.timestamp, f.odometry, std::nullopt, f.rgb};
    if (groundtruth && f.groundtruth) rec.groundtruth = f.groundtruth->head<4>();
    output.Add(rec, r);
  });
  return finish ? output.Finish(m.runtime, {{"source", "tiny"}}) : nlohmann::json();
}

TEST(MapOutputTest, WritesEveryOutputMatchingTheRuntime) {
  const fs::path out = testing::TestDir("mapout") / "run";
  Mapped m;
  const auto s = MapInto(m, out, true);
  for (const char* f :
       {"map.json", "config.json", "frames.jsonl", "trajectory.csv", "summary.json", "map.png", "map.html"}) {
    EXPECT_TRUE(fs::exists(out / f)) << f;
  }
  EXPECT_EQ(s["frames"], 300);
  EXPECT_EQ(s["frames_without_view"], 0) << "template view cells have no uncertainty limit";
  EXPECT_EQ(s["source"], "tiny");
  EXPECT_EQ(s["view_cells"].get<int>(), m.runtime.view_cells().size());
  EXPECT_EQ(s["experiences"].get<size_t>(), m.runtime.experience_map().experiences().size());
  EXPECT_GT(s["odometry_resets"].get<int>(), 0);
  EXPECT_TRUE(s.contains("map_error_m")) << "the flight has ground truth";
  const MapSnapshot saved = ReadMapFile((out / "map.json").string());
  EXPECT_EQ(saved.experiences.size(), m.runtime.experience_map().experiences().size());
  const cv::Mat png = cv::imread((out / "map.png").string());
  EXPECT_FALSE(png.empty());
  int files = 0;
  for (const auto& e : fs::directory_iterator(out)) files += e.is_regular_file();
  EXPECT_EQ(files, 16) << "no temporary files left";
  // summary.json lists the others, as they are: the standard formats too, raw odometry and
  // ground truth included since every frame has them.
  EXPECT_EQ(s["files"], RunManifest(out, {"config.json", "map.json", "map.png", "map.html", "frames.jsonl",
                                          "trajectory.csv", "map.g2o", "trajectory_online.tum",
                                          "trajectory_online.kitti", "trajectory_map.tum", "trajectory_map.kitti",
                                          "odometry.tum", "odometry.kitti", "groundtruth.tum", "groundtruth.kitti"}));
  EXPECT_NO_THROW(CheckRunFolder(out));
}

// Abandoned (an error mid-run): no partial file, and the folder it created goes too.
TEST(MapOutputTest, AnUnfinishedRunLeavesNoPartialFiles) {
  const fs::path out = testing::TestDir("mapout-abandon") / "run";
  Mapped m;
  MapInto(m, out, false);
  EXPECT_FALSE(fs::exists(out)) << "the folder the run created, left empty";
}

// A run abandoned before it saved anything leaves the finished run in its folder as it was; one
// that saved a map has replaced it, so the old summary goes with its first save.
TEST(MapOutputTest, AnAbandonedRunLeavesAFinishedRunUntouched) {
  const fs::path out = testing::TestDir("mapout-keep") / "run";
  {
    Mapped m;
    MapInto(m, out, true);
  }
  ASSERT_NO_THROW(CheckRunFolder(out));
  {
    Mapped m;
    MapInto(m, out, false);
  }
  EXPECT_NO_THROW(CheckRunFolder(out)) << "the finished run is still whole";
  {
    Mapped m;
    MapOutput output(out, {{"view_cells", {{"kind", "template"}}}});
    output.SaveMap(m.runtime);
  }
  EXPECT_FALSE(fs::exists(out / "summary.json")) << "the folder no longer holds one run";
  EXPECT_TRUE(fs::exists(out / "map.json")) << "the saved map stays";
}

// A commit refused because an output would land on a folder is refused before anything is
// removed or renamed: the finished run there stays whole (its summary.json, and its streamed
// files not replaced by the new run's).
TEST(MapOutputTest, ARefusedCommitLeavesTheFinishedRunWhole) {
  const fs::path out = testing::TestDir("mapout-refused") / "run";
  {
    Mapped m;
    MapInto(m, out, true, /*groundtruth=*/false);
  }
  ASSERT_FALSE(fs::exists(out / "groundtruth.tum")) << "a run without ground truth";
  fs::create_directories(out / "groundtruth.tum");  // in the way of the next run's
  ASSERT_NO_THROW(CheckRunFolder(out));
  const auto read = [](const fs::path& p) {
    return std::string(std::istreambuf_iterator<char>(std::ifstream(p).rdbuf()), {});
  };
  const std::string summary = read(out / "summary.json");
  {
    Mapped m;
    const std::string msg = testing::ErrorOf<std::runtime_error>([&] { MapInto(m, out, true); });
    testing::ExpectOneLineWith(msg, {(out / "groundtruth.tum").string() + ": is a folder"});
  }
  EXPECT_NO_THROW(CheckRunFolder(out)) << "the finished run is still whole";
  EXPECT_TRUE(read(out / "summary.json") == summary) << "its summary.json, as it was";
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name.find(".tmp-") == std::string::npos && name.rfind(".staging-", 0) != 0) << name << " left";
  }
}

// A second signal while the outputs are staged (StagedOutputs::ExitIfStoppedTwice) exits with
// 128 + it, removing the streamed files' temporaries and then the folder the run created, left
// empty by then. In a child process (a death test): both signals are raised there under a
// SecondStopDeferral, as while lslam-run writes its outputs, so the second is recorded and
// Finish takes it at its first check (after staging map.json and config.json).
TEST(MapOutputTest, ASecondStopWhileWritingRemovesTheFolderTheRunMade) {
  const fs::path out = testing::TestDir("mapout-second-stop") / "run";
  EXPECT_EXIT(
      {
        Mapped m;
        MapOutput output(out, {{"view_cells", {{"kind", "template"}}}});
        InstallStopHandlers();
        const SecondStopDeferral writing;
        std::raise(SIGINT);
        std::raise(SIGTERM);
        output.Finish(m.runtime, {});
      },
      ::testing::ExitedWithCode(128 + SIGTERM), "");
  EXPECT_FALSE(fs::exists(out)) << "the folder the run made, with nothing committed into it";
  EXPECT_TRUE(fs::exists(out.parent_path())) << "not a folder it did not make";
}

// A folder of the user's own is not taken over: a file lslam-run does not write, or a
// summary.json / config.json that are not a run's, is refused before anything is written.
TEST(MapOutputTest, RefusesAFolderThatIsNotARunOutput) {
  const fs::path dir = testing::TestDir("mapout-foreign");
  fs::create_directories(dir / "notes");
  std::ofstream(dir / "notes" / "todo.txt") << "mine\n";
  std::string msg = testing::ErrorOf<ConfigError>([&] { MapOutput((dir / "notes"), nlohmann::json::object()); });
  testing::ExpectOneLineWith(
      msg, {"--out " + (dir / "notes").string() + ": holds todo.txt, which lslam-run does not write"});
  fs::create_directories(dir / "mine");
  std::ofstream(dir / "mine" / "summary.json") << R"({"my": "results"})";
  std::ofstream(dir / "mine" / "config.json") << R"({"my": "settings"})";
  msg = testing::ErrorOf<ConfigError>([&] { MapOutput((dir / "mine"), nlohmann::json::object()); });
  testing::ExpectOneLineWith(msg, {"--out " + (dir / "mine").string() + ": summary.json is not an lslam-run summary"});
  fs::remove(dir / "mine" / "summary.json");
  msg = testing::ErrorOf<ConfigError>([&] { MapOutput((dir / "mine"), nlohmann::json::object()); });
  testing::ExpectOneLineWith(msg,
                             {"--out " + (dir / "mine").string() + ": neither an lslam-run summary.json nor map.json"});
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(dir / "mine" / "config.json")), nlohmann::json({{"my", "settings"}}));
  // An empty folder, and a run's own (here a killed run's temporary and saved map), are taken.
  fs::create_directories(dir / "empty");
  EXPECT_NO_THROW(CheckRunOutputFolder(dir / "empty"));
  Mapped m;
  {
    MapOutput output(dir / "killed", {{"view_cells", {{"kind", "template"}}}});
    output.SaveMap(m.runtime);
  }
  std::ofstream(dir / "killed" / "frames.jsonl.tmp-999999999-3") << "{}";
  EXPECT_NO_THROW(CheckRunOutputFolder(dir / "killed"));
}

// Staged files are renamed into place together or not at all: one that would land on a folder
// stops the commit before anything moves, and the staging folder is removed.
TEST(StagedOutputsTest, CommitIsAllOrNothing) {
  const fs::path dir = testing::TestDir("staged");
  std::ofstream(dir / "a.txt") << "old";
  fs::create_directories(dir / "b.txt");
  {
    StagedOutputs staged(dir);
    staged.Write("a.txt", "new");
    staged.Write("b.txt", "new");
    const std::string msg = testing::ErrorOf<std::runtime_error>([&] { staged.Commit(); });
    testing::ExpectOneLineWith(msg, {(dir / "b.txt").string() + ": is a folder"});
  }
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(std::ifstream(dir / "a.txt").rdbuf()), {}), "old");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir))
    entries += e.path().filename().string().rfind(".staging-", 0) == 0 ? 100 : 1;
  EXPECT_EQ(entries, 2) << "a.txt and the folder b.txt, no staging folder";
  {
    StagedOutputs staged(dir / "new" / "deep");
    staged.Write("maps/x.txt", "x");
  }
  EXPECT_FALSE(fs::exists(dir / "new")) << "folders it made and nothing committed into";
  {
    StagedOutputs staged(dir / "new");
    staged.Write("maps/x.txt", "x");
    staged.Commit();
  }
  EXPECT_TRUE(fs::exists(dir / "new" / "maps" / "x.txt"));
  // A kill -9 while staging left a folder; the next writer into `dir` removes it (not its own).
  fs::create_directories(dir / "new" / ".staging-999999999");
  std::ofstream(dir / "new" / ".staging-999999999" / "map.json") << "{}";
  { StagedOutputs staged(dir / "new"); }
  EXPECT_FALSE(fs::exists(dir / "new" / ".staging-999999999"));
  EXPECT_TRUE(fs::exists(dir / "new" / "maps" / "x.txt"));
}

TEST(SaveScheduleTest, ParsesFramesOrSecondsAndRefusesTheRest) {
  EXPECT_EQ(SaveSchedule::Parse("100").frames, 100);
  EXPECT_EQ(SaveSchedule::Parse("30s").seconds, 30.0);
  EXPECT_EQ(SaveSchedule::Parse("").frames, 0);
  EXPECT_EQ(SaveSchedule::Parse("0").frames, 0);
  EXPECT_EQ(SaveSchedule::Parse("0").seconds, 0.0);
  for (const char* bad : {"x", "-5", "1.5", "s", "10m", "1e99", "0.5"}) {
    const std::string msg = testing::ErrorOf<ConfigError>([&] { SaveSchedule::Parse(bad); });
    EXPECT_NE(msg.find("--save-every: '" + std::string(bad) + "'"), std::string::npos) << msg;
  }
}

TEST(SaveScheduleTest, IsDueEveryNFramesOrSeconds) {
  SaveSchedule frames = SaveSchedule::Parse("3");
  std::vector<int> due;
  for (int n = 1; n <= 7; ++n) {
    if (frames.Due(n, 0.0)) due.push_back(n);
  }
  EXPECT_EQ(due, (std::vector<int>{3, 6}));
  SaveSchedule seconds = SaveSchedule::Parse("2s");
  due.clear();
  for (int n = 0; n <= 10; ++n) {
    if (seconds.Due(n, 0.5 * n)) due.push_back(n);  // two frames a second
  }
  EXPECT_EQ(due, (std::vector<int>{4, 8}));
  SaveSchedule never = SaveSchedule::Parse("");
  EXPECT_FALSE(never.Due(1000000, 1e6));
}

}  // namespace
}  // namespace lslam
