#include "latentslam/util/atomic_file.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "flight_fixtures.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string Read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFileTest, ReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path dir = testing::TestDir("atomic");
  WriteFileAtomically(dir / "a.txt", "first version, longer\n");
  WriteFileAtomically(dir / "a.txt", "second\n");
  EXPECT_EQ(Read(dir / "a.txt"), "second\n");
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 1);
}

TEST(AtomicFileTest, FailureNamesThePathAndLeavesNothing) {
  const fs::path dir = testing::TestDir("atomic-fail");
  const fs::path target = dir / "missing-folder" / "a.txt";
  const std::string msg = testing::ErrorOf<std::runtime_error>([&] { WriteFileAtomically(target, "x"); });
  EXPECT_NE(msg.find(target.string()), std::string::npos) << msg;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(AtomicFileTest, TemporaryNamesAreUniqueAndBesideTheTarget) {
  const fs::path p = "/some/dir/out.json";
  const fs::path a = TemporaryPathFor(p), b = TemporaryPathFor(p);
  EXPECT_NE(a, b);
  EXPECT_EQ(a.parent_path(), p.parent_path());
  EXPECT_NE(a.filename().string().find("out.json"), std::string::npos);
}

TEST(AtomicFileTest, CommitMovesTheTemporaryIntoPlace) {
  const fs::path dir = testing::TestDir("atomic-commit");
  const fs::path tmp = TemporaryPathFor(dir / "b.txt");
  std::ofstream(tmp) << "streamed\n";
  CommitFile(tmp, dir / "b.txt");
  EXPECT_FALSE(fs::exists(tmp));
  EXPECT_EQ(Read(dir / "b.txt"), "streamed\n");
}

// What a second Ctrl-C does before it exits: every temporary still being written is removed.
TEST(AtomicFileTest, RemoveTemporariesNowRemovesOpenStreamedFiles) {
  const fs::path dir = testing::TestDir("atomic-signal");
  StreamedFile a(dir / "frames.jsonl"), b(dir / "trajectory.csv");
  std::fputs("row\n", a.get());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2);
  RemoveTemporariesNow();
  EXPECT_TRUE(fs::is_empty(dir));
}

// After a kill -9 a run's temporaries stay; the next run in the folder removes those whose
// process is gone and keeps those of a process that still writes.
TEST(AtomicFileTest, RemovesStaleTemporariesOfDeadProcessesOnly) {
  const fs::path dir = testing::TestDir("atomic-stale");
  // A pid that does not run: the highest pid this kernel can give, plus one.
  std::ifstream max_pid("/proc/sys/kernel/pid_max");
  long dead = 4194304;
  max_pid >> dead;
  const fs::path stale = dir / ("map.json.tmp-" + std::to_string(dead + 1) + "-0");
  const fs::path live = TemporaryPathFor(dir / "map.json");  // this process's
  std::ofstream(stale) << "half";
  std::ofstream(live) << "being written";
  std::ofstream(dir / "notes.tmp-x") << "not ours";
  EXPECT_EQ(RemoveStaleTemporaries(dir), 1);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(dir / "notes.tmp-x"));
}

}  // namespace
}  // namespace lslam
