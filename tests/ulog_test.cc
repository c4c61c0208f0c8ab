// The ULog reader on PX4's two real sample logs (../shared/data/real/px4), against numbers read
// from them by an independent parser (a few lines of Python struct unpacking), and on damaged
// copies of them.
#include "latentslam/import/ulog.h"

#include <gtest/gtest.h>

#include <fstream>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;

std::string Sample(const std::string& name) { return testing::RealDataDir() + "/px4/" + name; }

TEST(ULogTest, ReadsTheOldFormatSample) {
  const std::string path = Sample("sample.ulg");
  LSLAM_SKIP_UNLESS_EXISTS(path);
  const ULogFile log(path);
  EXPECT_EQ(log.version(), 0);
  EXPECT_EQ(log.start_us(), 112500176u);
  EXPECT_EQ(log.dropouts(), 4);
  EXPECT_EQ(log.topics().size(), 15u) << "topics with data";
  EXPECT_EQ(log.count("vehicle_local_position"), 678u);
  EXPECT_EQ(log.count("actuator_controls_0"), 3269u);
  EXPECT_TRUE(log.has_field("vehicle_local_position", "yaw"));
  EXPECT_FALSE(log.has_field("vehicle_local_position", "heading")) << "an older log: yaw, not heading";
  const auto p = log.Read("vehicle_local_position", {"x", "y", "z"});
  ASSERT_EQ(p.timestamp_us.size(), 678u);
  EXPECT_EQ(p.timestamp_us[300], 143036594u);
  EXPECT_FLOAT_EQ(float(p.columns[2][300]), 0.09590945f);
  EXPECT_EQ(p.columns[0][300], 0.0);
  const auto a = log.Read("actuator_controls_0", {"control[0]", "control[1]", "control[2]", "control[3]"});
  EXPECT_FLOAT_EQ(float(a.columns[0][1000]), -0.04267421f);
  EXPECT_FLOAT_EQ(float(a.columns[1][1000]), -0.1005615f);
  EXPECT_FLOAT_EQ(float(a.columns[2][1000]), -0.02603581f);
  EXPECT_EQ(a.columns[3][1000], 0.0);
}

TEST(ULogTest, ReadsTheNewFormatSampleWithFlagBitsAndMultiInstanceTopics) {
  const std::string path = Sample("sample_log_small.ulg");
  LSLAM_SKIP_UNLESS_EXISTS(path);
  const ULogFile log(path);
  EXPECT_EQ(log.version(), 1);
  EXPECT_EQ(log.dropouts(), 1);
  EXPECT_DOUBLE_EQ(log.dropout_ms(), 30);
  EXPECT_EQ(log.topics().size(), 70u) << "(topic, instance) pairs with data: 55 names";
  EXPECT_EQ(log.count("vehicle_local_position"), 636u);
  EXPECT_TRUE(log.has_field("vehicle_local_position", "heading"));
  EXPECT_TRUE(log.has_field("vehicle_rates_setpoint", "thrust_body[2]"));
  EXPECT_FALSE(log.has_field("vehicle_rates_setpoint", "thrust_body[3]"));
  EXPECT_FALSE(log.has_field("vehicle_rates_setpoint", "thrust_body")) << "an array needs its index";
  EXPECT_FALSE(log.info().empty());
  const auto p = log.Read("vehicle_local_position", {"z"});
  EXPECT_EQ(p.timestamp_us.front(), 20321827u);
  EXPECT_EQ(p.timestamp_us[300], 23469700u);
  EXPECT_FLOAT_EQ(float(p.columns[0][300]), -0.5942005f);
  const auto a = log.Read("actuator_controls_0", {"control[0]", "control[1]", "control[2]"});
  EXPECT_FLOAT_EQ(float(a.columns[0][1000]), -0.03880599f);
  EXPECT_FLOAT_EQ(float(a.columns[1][1000]), 0.03667295f);
  EXPECT_FLOAT_EQ(float(a.columns[2][1000]), 0.03227007f);
  const std::string missing = testing::ErrorOf<DataError>([&] { log.Read("vehicle_local_position", {"speed"}); });
  testing::ExpectOneLineWith(missing, {path, "topic 'vehicle_local_position': no field 'speed'"});
  const std::string absent = testing::ErrorOf<DataError>([&] { log.Read("camera_capture", {}); });
  testing::ExpectOneLineWith(absent, {path, "topic 'camera_capture' is not in the log"});
}

// A damaged copy of a sample: `edit` changes its bytes.
class BadULogTest : public ::testing::Test {
 protected:
  std::string Damaged(const std::string& sample, const std::function<void(std::string&)>& edit) {
    std::ifstream in(Sample(sample), std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    edit(bytes);
    const fs::path out =
        testing::TestDir("ulog-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name())) /
        sample;
    std::ofstream(out, std::ios::binary) << bytes;
    return out.string();
  }
  void SetUp() override { LSLAM_SKIP_UNLESS_EXISTS(Sample("sample_log_small.ulg")); }
};

TEST_F(BadULogTest, WrongMagic) {
  const auto path = Damaged("sample_log_small.ulg", [](std::string& b) { b[0] = 'X'; });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{path}; }), {path, "not a ULog file"});
}

TEST_F(BadULogTest, TruncatedInTheMiddleOfAMessage) {
  const auto path = Damaged("sample_log_small.ulg", [](std::string& b) { b.resize(b.size() / 2); });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{path}; }),
                             {path, "truncated: the '", "but the file ends after"});
  const auto header = Damaged("sample_log_small.ulg", [](std::string& b) { b.resize(10); });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{header}; }), {header, "not a ULog file"});
}

TEST_F(BadULogTest, AnIncompatibleFlagThisReaderDoesNotKnow) {
  // The flag-bits message follows the 16-byte header: 3 bytes of message header, 8 compat bytes.
  const auto path = Damaged("sample_log_small.ulg", [](std::string& b) { b[16 + 3 + 8] = 0x02; });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{path}; }),
                             {path, "incompatible ULog flags", "incompat_flags 0200000000000000"});
}

TEST_F(BadULogTest, AppendedDataOutsideTheFile) {
  const auto path = Damaged("sample_log_small.ulg", [](std::string& b) {
    b[16 + 3 + 8] = 0x01;  // DATA_APPENDED
    const uint64_t offset = b.size() + 100;
    std::memcpy(&b[16 + 3 + 16], &offset, 8);
  });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{path}; }),
                             {path, "appended data offset", "outside the file"});
}

TEST_F(BadULogTest, DataForAnIdNoSubscriptionDefined) {
  // The first data message's id (after its 3-byte header) set to one no add-logged message uses.
  const auto path = Damaged("sample_log_small.ulg", [](std::string& b) {
    size_t pos = 16;
    while (pos + 3 <= b.size()) {
      uint16_t size;
      std::memcpy(&size, &b[pos], 2);
      if (b[pos + 2] == 'D') {
        const uint16_t id = 60000;
        std::memcpy(&b[pos + 3], &id, 2);
        return;
      }
      pos += 3 + size;
    }
  });
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{path}; }),
                             {path, "for id 60000, which no add-logged message defined"});
}

// Appended data (the DATA_APPENDED flag): the main part ends inside a message the logger had
// not finished, and the appended part (here: the rest of the real log from a later message on)
// starts at the flag bits' offset. Every complete message is read, the unfinished one skipped.
TEST_F(BadULogTest, AppendedDataIsFollowedPastAnUnfinishedMessage) {
  size_t lost_data = 0;  // data messages among the ten cut out
  const auto path = Damaged("sample_log_small.ulg", [&](std::string& b) {
    std::vector<size_t> starts;
    for (size_t pos = 16; pos + 3 <= b.size();) {
      starts.push_back(pos);
      uint16_t size;
      std::memcpy(&size, &b[pos], 2);
      pos += 3 + size;
    }
    const size_t m = starts.size() / 2;
    for (size_t i = m; i < m + 10; ++i) lost_data += b[starts[i] + 2] == 'D' ? 1 : 0;
    const uint64_t cut = starts[m] + 5;  // inside message m
    b[16 + 3 + 8] = 0x01;                // DATA_APPENDED
    std::memcpy(&b[16 + 3 + 16], &cut, 8);
    b = b.substr(0, cut) + b.substr(starts[m + 10]);
  });
  const ULogFile log(path), whole(Sample("sample_log_small.ulg"));
  size_t total = 0, total_whole = 0;
  for (const auto& t : whole.topics()) total_whole += whole.count(t);
  for (const auto& t : log.topics()) total += log.count(t);
  ASSERT_GT(lost_data, 0u);
  EXPECT_EQ(total, total_whole - lost_data);
}

TEST(ULogTest, AMissingFileNamesIt) {
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { ULogFile{"/nonexistent/x.ulg"}; }),
                             {"/nonexistent/x.ulg: cannot open it"});
}

}  // namespace
}  // namespace lslam
