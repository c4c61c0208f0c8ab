// TensorBoard event files written by EventFileWriter, read back by an independent reader
// (tests/python/read_tfevents.py: its own CRC-32C, the protobuf library's parser).
#include "latentslam/io/event_file.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <iterator>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "flight_fixtures.h"
#include "latentslam/util/checksum.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using Json = nlohmann::json;

#define LSLAM_SKIP_WITHOUT_PROTOBUF(python) \
  if ((python).empty()) GTEST_SKIP() << "/usr/bin/python3 with google.protobuf not found (Debian's python3-protobuf)"

testing::CommandResult ReadEvents(const std::string& python, const fs::path& file) {
  return testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/read_tfevents.py " + file.string());
}

std::vector<Json> Lines(const std::string& text) {
  std::vector<Json> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(Json::parse(line));
  return out;
}

TEST(Crc32cTest, TheCheckValueOfCastagnoli) {
  EXPECT_EQ(Crc32c("123456789", 9), 0xE3069283u);  // the standard check value (RFC 3720, B.4)
  EXPECT_EQ(Crc32c("", 0), 0u);
  const std::string zeros(32, '\0');
  EXPECT_EQ(Crc32c(zeros.data(), zeros.size()), 0x8A9136AAu);  // RFC 3720, B.4: 32 bytes of zeros
}

TEST(EventFileTest, ScalarsAndImagesReadBackWithAnIndependentReader) {
  const std::string python = testing::PythonWithProtobuf();
  LSLAM_SKIP_WITHOUT_PROTOBUF(python);
  const fs::path dir = testing::TestDir("event-file");
  cv::Mat bgr(24, 40, CV_8UC3);
  for (int y = 0; y < bgr.rows; ++y) {
    for (int x = 0; x < bgr.cols; ++x) bgr.at<cv::Vec3b>(y, x) = cv::Vec3b(uchar(x * 6), uchar(y * 10), 200);
  }
  std::vector<uchar> encoded;
  ASSERT_TRUE(cv::imencode(".png", bgr, encoded));
  const std::string png(encoded.begin(), encoded.end());
  fs::path path;
  {
    EventFileWriter w(dir);
    path = w.path();
    w.AddScalar("train/free_energy", 12345.678, 10);
    w.AddScalar("validation/kl", -0.25, 18);
    w.AddScalar("train/big_step", 3.0, int64_t(1) << 40);
    w.AddPngImage("reconstructions", png, 45);
    EXPECT_THROW(w.AddPngImage("x", "not a png at all, but long enough to read", 1), std::invalid_argument);
  }
  EXPECT_EQ(path.parent_path(), dir);
  EXPECT_EQ(path.filename().string().rfind("events.out.tfevents.", 0), 0u) << path;
  const auto r = ReadEvents(python, path);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto events = Lines(r.output);
  ASSERT_EQ(events.size(), 6u) << r.output;
  EXPECT_EQ(events[0]["file_version"], "brain.Event:2");
  EXPECT_EQ(events[1]["session_log"], 1) << "a session START";
  EXPECT_EQ(events[1]["step"], 0);
  EXPECT_EQ(events[2]["step"], 10);
  EXPECT_EQ(events[2]["scalars"]["train/free_energy"].get<double>(), double(float(12345.678)));
  EXPECT_EQ(events[3]["step"], 18);
  EXPECT_EQ(events[3]["scalars"]["validation/kl"].get<double>(), -0.25);
  EXPECT_EQ(events[4]["step"], int64_t(1) << 40);
  const Json image = events[5]["images"]["reconstructions"];
  EXPECT_EQ(events[5]["step"], 45);
  EXPECT_EQ(image["height"], 24);
  EXPECT_EQ(image["width"], 40);
  EXPECT_EQ(image["colorspace"], 3);
  EXPECT_EQ(image["png_bytes"], png.size());
  for (const auto& e : events) EXPECT_GT(e["wall_time"].get<double>(), 1.7e9) << e.dump();

  // The framing is real: one flipped byte in a record's data fails its CRC.
  std::ifstream in(path, std::ios::binary);
  std::string bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  in.close();
  bytes[bytes.size() - 10] ^= 0x01;
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const auto damaged = ReadEvents(python, path);
  EXPECT_NE(damaged.status, 0);
  EXPECT_NE(damaged.output.find("record 5: the data's CRC does not match"), std::string::npos) << damaged.output;
}

// A resumed training's file starts its session at a later step, where TensorBoard drops the
// earlier file's events from.
TEST(EventFileTest, AResumedFileStartsItsSessionAtItsStep) {
  const std::string python = testing::PythonWithProtobuf();
  LSLAM_SKIP_WITHOUT_PROTOBUF(python);
  const fs::path dir = testing::TestDir("event-file-resumed");
  fs::path path;
  {
    EventFileWriter w(dir, 201);
    path = w.path();
    w.AddScalar("train/nll", 1.5, 210);
  }
  const auto r = ReadEvents(python, path);
  ASSERT_EQ(r.status, 0) << r.output;
  const auto events = Lines(r.output);
  ASSERT_EQ(events.size(), 3u) << r.output;
  EXPECT_EQ(events[1]["step"], 201);
  EXPECT_EQ(events[1]["session_log"], 1);
  EXPECT_EQ(events[2]["scalars"]["train/nll"], 1.5);
}

TEST(EventFileTest, AFolderThatCannotBeWrittenIsAnErrorNamingTheFile) {
  const fs::path missing = testing::TestDir("event-file-missing") / "no" / "such";
  try {
    EventFileWriter w(missing);
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string() + "/events.out.tfevents."), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot be written"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace lslam
