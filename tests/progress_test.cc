#include "latentslam/util/progress.h"

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdio>
#include <string>

namespace lslam {
namespace {

// What a ProgressLine printed into a temporary file.
struct Captured {
  std::FILE* f = std::tmpfile();
  ~Captured() { std::fclose(f); }
  std::string Text() const {
    std::fflush(f);
    std::rewind(f);
    std::string s;
    for (int c; (c = std::fgetc(f)) != EOF;) s += char(c);
    return s;
  }
};

int Lines(const std::string& s) {
  int n = 0;
  for (const char c : s) n += c == '\n';
  return n;
}

TEST(ProgressTest, FormatsDurationsAndBars) {
  EXPECT_EQ(FormatDuration(0), "0m00s");
  EXPECT_EQ(FormatDuration(245.9), "4m05s");
  EXPECT_EQ(FormatDuration(3720), "1h02m");
  EXPECT_EQ(FormatDuration(-5), "0m00s");
  EXPECT_EQ(ProgressBar(0.5, 10), "#####.....");
  EXPECT_EQ(ProgressBar(2.0, 4), "####");
}

TEST(ProgressTest, OneLineTellsDoneRateAndTimeLeft) {
  Captured out;
  const ProgressLine p("frames", 1500, {5.0, out.f, 0});
  EXPECT_EQ(p.Text(300, 10.0), "frames 300/1500 [######........................]  20 % | 30 frames/s | ETA 0m40s");
  const ProgressLine live("frames", 0, {5.0, out.f, 0});
  EXPECT_EQ(live.Text(300, 10.0), "frames 300 | 30 frames/s");
}

// Not a terminal (a CI log): one full line every interval, none in between, nothing at the end.
TEST(ProgressTest, WritesALineEveryIntervalIntoALog) {
  Captured out;
  {
    ProgressLine p("frames", 100, {5.0, out.f, 0});
    for (int i = 0; i <= 12; ++i) p.Update(i * 8, double(i));  // 8 frames a second for 12 s
  }
  const std::string s = out.Text();
  EXPECT_EQ(Lines(s), 2) << s;  // at 5 s and 10 s
  EXPECT_EQ(s.find('\r'), std::string::npos);
  EXPECT_NE(s.find("frames 40/100"), std::string::npos) << s;
  EXPECT_NE(s.find("frames 80/100"), std::string::npos) << s;
}

// A terminal: the line is redrawn in place and ended with a newline by Finish().
TEST(ProgressTest, RedrawsInPlaceOnATerminal) {
  Captured out;
  ProgressLine p("frames", 10, {5.0, out.f, 1});
  for (int i = 0; i <= 10; ++i) p.Update(i, 0.5 * i);
  p.Finish();
  const std::string s = out.Text();
  EXPECT_GE(std::count(s.begin(), s.end(), '\r'), 10) << s;
  EXPECT_EQ(Lines(s), 1) << s;
  EXPECT_NE(s.find("frames 10/10"), std::string::npos) << s;
}

TEST(ProgressTest, LogLevelWarnSilencesIt) {
  Captured out;
  const auto level = spdlog::get_level();
  spdlog::set_level(spdlog::level::warn);
  {
    ProgressLine p("frames", 10, {5.0, out.f, 1});
    for (int i = 0; i <= 10; ++i) p.Update(i, double(i));
  }
  spdlog::set_level(level);
  EXPECT_EQ(out.Text(), "");
}

}  // namespace
}  // namespace lslam
