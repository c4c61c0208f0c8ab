#include "latentslam/util/atomic_file.h"

#include <gtest/gtest.h>

#include <fstream>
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

}  // namespace
}  // namespace lslam
