// Safe stops of a real lslam-run process (util/stop_signal.h, issue 15): real signals sent by a
// shell to the running binary, and the files checked afterwards. The run maps the two-lap tiny
// lab flight at its real frame rate (--realtime, 10 frames/s: a minute), so a signal a second
// after it starts mapping lands mid-run.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "flight_fixtures.h"
#include "lab_fixture.h"
#include "latentslam/io/map_file.h"
#include "latentslam/io/run_manifest.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

std::string RunCommandLine() {
  return std::string(LSLAM_APP_DIR) + "/lslam-run --log-level warn --view-cells template --flight " +
         testing::TinyLabFlight(testing::kTinyLabTwoLaps).string();
}

// Starts `run` in the background, runs `then` in the shell ($p is its pid), and waits for it:
// the status is the run's.
testing::CommandResult RunAndSignal(const std::string& run, const std::string& then) {
  return testing::RunCommand("bash -c '" + run + " & p=$!; " + then + "; wait $p'");
}

// Shell: wait (up to 60 s) until the run in `out` is mapping, i.e. its streamed files exist (its
// signal handlers are installed by then; a background job ignores SIGINT until they are).
std::string WhenMapping(const fs::path& out) {
  return "for i in $(seq 600); do ls " + out.string() + "/*.tmp-* >/dev/null 2>&1 && break; sleep 0.1; done";
}

std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> t;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) t.push_back(e.path().filename().string());
  }
  return t;
}

std::string Join(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += n + " ";
  return s;
}

int Rows(const fs::path& p) {
  std::ifstream in(p);
  int n = 0;
  for (std::string line; std::getline(in, line);) ++n;
  return n;
}

// Ctrl-C or SIGTERM: the frame finishes, every output is written whole, the summary says the
// run was interrupted, no temporary stays, exit 0; the map loads.
TEST(SafeStopTest, FirstSignalFinishesTheFrameAndWritesEveryOutput) {
  for (const char* sig : {"INT", "TERM"}) {
    const fs::path out = testing::TestDir(std::string("safe-stop-") + sig);
    const auto r = RunAndSignal(RunCommandLine() + " --realtime --out " + out.string(),
                                WhenMapping(out) + "; sleep 1; kill -" + sig + " $p");
    ASSERT_EQ(r.status, 0) << sig << ": " << r.output;
    for (const char* f : {"map.json", "trajectory.csv", "frames.jsonl", "summary.json", "map.png", "config.json"}) {
      EXPECT_TRUE(fs::exists(out / f)) << sig << ": " << f;
    }
    EXPECT_TRUE(Temporaries(out).empty()) << sig << ": " << Join(Temporaries(out));
    std::ifstream in(out / "summary.json");
    const Json s = Json::parse(in);
    EXPECT_TRUE(s["interrupted"].get<bool>()) << sig;
    const int frames = s["frames"];
    EXPECT_GT(frames, 0) << sig;
    EXPECT_LT(frames, testing::kTinyLabTwoLaps) << sig << ": the signal came a minute early";
    EXPECT_EQ(Rows(out / "frames.jsonl"), frames) << sig;
    EXPECT_EQ(Rows(out / "trajectory.csv"), frames + 1) << sig << ": header and one row per frame";
    EXPECT_EQ(ReadMapFile((out / "map.json").string()).experiences.size(), s["experiences"].get<size_t>()) << sig;
  }
}

// A second signal exits at once (128 + its number) and still leaves no temporary behind.
TEST(SafeStopTest, SecondSignalExitsAtOnceLeavingNoPartialFile) {
  const fs::path out = testing::TestDir("safe-stop-twice");
  // Two different signals: a second SIGINT could merge with a first one not yet handled.
  const auto r = RunAndSignal(RunCommandLine() + " --realtime --out " + out.string(),
                              WhenMapping(out) + "; sleep 1; kill -INT $p; kill -TERM $p");
  // 128 + whichever of the two was handled second.
  EXPECT_TRUE(r.status == 128 + 2 || r.status == 128 + 15) << r.status << ": " << r.output;
  EXPECT_TRUE(Temporaries(out).empty()) << Join(Temporaries(out));
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().extension() == ".json") {
      std::ifstream in(e.path());
      EXPECT_NO_THROW(Json::parse(in)) << e.path() << " is whole";
    }
  }
}

// A second signal while the outputs are being written (issue 25): the process exits with 128 +
// it, and the folder is never half old, half new. Either the second signal came before the
// commit and the folder is as it was (the last periodic map.json, loadable; none of the new
// outputs, no staging folder or temporary), or during the commit, which it waits for (a finished
// run). The second signal follows the first one's "writing the outputs" line within a few
// milliseconds, before the commit nearly always: up to five runs must show that case at least once.
TEST(SafeStopTest, SecondSignalWhileWritingKeepsTheLastCompleteSave) {
  bool before_commit = false;
  for (int attempt = 0; attempt < 5 && !before_commit; ++attempt) {
    const fs::path out = testing::TestDir("safe-stop-writing-" + std::to_string(attempt));
    const fs::path err = out.parent_path() / (out.filename().string() + ".err");
    const auto r =
        RunAndSignal(RunCommandLine() + " --realtime --save-every 5 --out " + out.string() + " 2>" + err.string(),
                     "for i in $(seq 600); do [ -f " + (out / "map.json").string() +
                         " ] && break; sleep 0.1; done; sleep 1; kill -INT $p; until grep -q \"writing the outputs\" " +
                         err.string() + "; do sleep 0.002; done; kill -TERM $p");
    ASSERT_EQ(r.status, 128 + 15) << r.output;
    EXPECT_TRUE(Temporaries(out).empty()) << Join(Temporaries(out));
    std::vector<std::string> entries;
    for (const auto& e : fs::directory_iterator(out)) entries.push_back(e.path().filename().string());
    if (fs::exists(out / "summary.json")) {
      EXPECT_NO_THROW(CheckRunFolder(out)) << "committed whole: " << Join(entries);
      continue;
    }
    before_commit = true;
    EXPECT_EQ(entries, std::vector<std::string>{"map.json"}) << "only the last periodic save: " << Join(entries);
    EXPECT_NO_THROW(ReadMapFile((out / "map.json").string()));
  }
  EXPECT_TRUE(before_commit) << "the second signal never came before the commit";
}

// kill -9 cannot be caught: --save-every keeps a whole map.json on disk, the next run into the
// folder clears the dead run's temporaries, and --load-map continues from the saved map.
TEST(SafeStopTest, KillNineKeepsTheLastSavedMapToContinueFrom) {
  const fs::path out = testing::TestDir("safe-stop-kill9");
  const auto killed = RunAndSignal(RunCommandLine() + " --realtime --save-every 5 --out " + out.string(),
                                   "for i in $(seq 600); do [ -f " + (out / "map.json").string() +
                                       " ] && break; sleep 0.1; done; sleep 1; kill -9 $p");
  EXPECT_EQ(killed.status, 128 + 9) << killed.output;
  ASSERT_TRUE(fs::exists(out / "map.json"));
  EXPECT_FALSE(Temporaries(out).empty()) << "the killed run's streamed files";
  const fs::path saved = out.parent_path() / "safe-stop-kill9-map.json";
  fs::copy_file(out / "map.json", saved, fs::copy_options::overwrite_existing);
  const size_t experiences = ReadMapFile(saved.string()).experiences.size();
  EXPECT_GE(experiences, 5u) << "saved after at least 5 frames";

  const auto r = testing::RunCommand(RunCommandLine() + " --first-frame 100 --max-frames 20 --load-map " +
                                     saved.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(Temporaries(out).empty()) << Join(Temporaries(out));
  std::ifstream in(out / "summary.json");
  EXPECT_GT(Json::parse(in)["experiences"].get<size_t>(), experiences);
}

TEST(SafeStopTest, BadSaveEveryIsAConfigError) {
  const fs::path out = testing::TestDir("safe-stop-bad");
  const auto r = testing::RunCommand(RunCommandLine() + " --save-every 10m --out " + (out / "run").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--save-every: '10m' is not a number of frames"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "run"));
}

}  // namespace
}  // namespace lslam
