// The apps on a full disk: a real tmpfs, mounted small (skipped where this process may not
// mount). Each must fail with one line saying no space is left, exit 1, leave no temporary file,
// and leave what was there before intact.
#include <gtest/gtest.h>
#include <sys/mount.h>
#include <sys/statvfs.h>

#include <filesystem>
#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/checksum.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string App(const std::string& name) { return std::string(LSLAM_APP_DIR) + "/lslam-" + name; }

// Files under `dir` whose name holds ".tmp-" (what atomic writes leave when they fail badly).
std::vector<std::string> Temporaries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path().string());
  }
  return out;
}

// The error line of an app: exactly one line on its output.
void ExpectNoSpaceError(const testing::CommandResult& r, const std::string& app) {
  EXPECT_EQ(r.status, 1) << r.output;
  testing::ExpectOneLineWith(r.output.substr(0, r.output.find_last_not_of('\n') + 1),
                             {"lslam-" + app + ": error: ", "No space left on device"});
}

class FullDiskTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ =
        testing::TestDir(std::string("full-disk-") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    disk_ = dir_ / "disk";
    fs::create_directories(disk_);
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
  }
  // Mounts a tmpfs of `bytes` at disk_; false (and the test skips) where that is not allowed.
  bool Mount(size_t bytes) {
    const std::string options = "size=" + std::to_string(bytes);
    mounted_ = ::mount("tmpfs", disk_.c_str(), "tmpfs", 0, options.c_str()) == 0;
    return mounted_;
  }
  // Fills the disk up to `leave` free bytes.
  void Fill(size_t leave) {
    struct statvfs s {};
    ASSERT_EQ(::statvfs(disk_.c_str(), &s), 0);
    const size_t free = size_t(s.f_bavail) * s.f_frsize;
    ASSERT_GT(free, leave);
    std::ofstream filler(disk_ / "filler", std::ios::binary);
    const std::string block(4096, 'x');
    for (size_t n = 0; n + block.size() <= free - leave; n += block.size()) filler << block;
  }
  fs::path dir_, disk_;
  bool mounted_ = false;
};

#define LSLAM_MOUNT_OR_SKIP(bytes) \
  if (!Mount(bytes)) GTEST_SKIP() << "cannot mount a tmpfs here (needs CAP_SYS_ADMIN): skipped"

TEST_F(FullDiskTest, SynthSaysSoAndLeavesNoFile) {
  LSLAM_MOUNT_OR_SKIP(256 * 1024);
  const auto r =
      testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + (disk_ / "t.h5").string());
  ExpectNoSpaceError(r, "synth");
  EXPECT_EQ(r.output.find("Segmentation"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_empty(disk_)) << "left behind: " << fs::directory_iterator(disk_)->path();
}

TEST_F(FullDiskTest, RunSaysSoAndLeavesNoTemporaries) {
  const fs::path flight = dir_ / "tiny.h5";
  ASSERT_EQ(testing::RunCommand(App("synth") + " --preset tiny --log-level warn --out " + flight.string()).status, 0);
  LSLAM_MOUNT_OR_SKIP(64 * 1024);
  const auto r = testing::RunCommand(App("run") + " --log-level warn --view-cells template --flight " +
                                     flight.string() + " --out " + (disk_ / "run").string());
  ExpectNoSpaceError(r, "run");
  EXPECT_EQ(Temporaries(disk_), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(disk_ / "run" / "summary.json")) << "a failed run must not read as finished";
}

// The checkpoint save fails; the previous checkpoint survives, and with space again the run
// resumes from it.
TEST_F(FullDiskTest, TrainKeepsThePreviousCheckpoint) {
  for (const auto& [name, seed] : {std::pair{"a.h5", 11}, std::pair{"b.h5", 12}}) {
    const auto r = testing::RunCommand(App("synth") + " --preset tiny --log-level warn --seed " + std::to_string(seed) +
                                       " --out " + (dir_ / name).string());
    ASSERT_EQ(r.status, 0) << r.output;
  }
  LSLAM_MOUNT_OR_SKIP(64 * 1024 * 1024);
  const fs::path run = disk_ / "run";
  const std::string train = App("train") + " --threads 1 --log-level warn";
  auto r = testing::RunCommand(train + " --config " + LSLAM_SOURCE_DIR + "/configs/train/tiny.json --data " +
                               (dir_ / "a.h5").string() + " " + (dir_ / "b.h5").string() + " --out " + run.string() +
                               " --set train.max_steps=20");
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path checkpoint = run / "checkpoints" / "checkpoint.pt";
  const std::string before = FileChecksum(checkpoint);
  Fill(fs::file_size(checkpoint) / 2);  // room for the small files, not for a checkpoint
  r = testing::RunCommand(train + " --resume " + run.string() + " --set train.max_steps=0");
  ExpectNoSpaceError(r, "train");
  EXPECT_EQ(r.output.find("Aborted"), std::string::npos) << r.output;
  EXPECT_EQ(FileChecksum(checkpoint), before);
  EXPECT_EQ(Temporaries(disk_), std::vector<std::string>{});
  fs::remove(disk_ / "filler");
  r = testing::RunCommand(train + " --resume " + run.string() + " --set train.max_steps=0");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(FileChecksum(checkpoint), before);
}

}  // namespace
}  // namespace lslam
