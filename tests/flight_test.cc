#include "latentslam/io/flight.h"

#include <H5Cpp.h>
#include <gtest/gtest.h>

#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "flight_fixtures.h"
#include "latentslam/io/flight_trial_read.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using testing::MakeSampleFlight;
using testing::SampleFlight;
using testing::WriteSampleFlight;

void ExpectSameTracks(const FlightTracks& a, const FlightTracks& b) {
  EXPECT_EQ(a.timestamps, b.timestamps);
  EXPECT_EQ(a.action_names, b.action_names);
  EXPECT_EQ(a.actions, b.actions);
  EXPECT_EQ(a.odometry, b.odometry);
  EXPECT_EQ(a.groundtruth_columns, b.groundtruth_columns);
  ASSERT_EQ(a.groundtruth.rows(), b.groundtruth.rows());
  EXPECT_EQ(a.groundtruth, b.groundtruth);
}

TEST(FlightTest, RoundTripIsBitExact) {
  const fs::path dir = testing::TestDir("flight-roundtrip");
  for (const bool gt : {true, false}) {
    const SampleFlight f = MakeSampleFlight(13, 12, 20, gt);
    const fs::path path = dir / (gt ? "gt.h5" : "nogt.h5");
    WriteSampleFlight(path, f);
    const FlightReader r(path);
    EXPECT_EQ(r.size(), 13u);
    EXPECT_EQ(r.height(), 12);
    EXPECT_EQ(r.width(), 20);
    EXPECT_EQ(r.tracks().has_groundtruth(), gt);
    ExpectSameTracks(r.tracks(), f.tracks);
    std::vector<uint8_t> all(r.size() * r.frame_bytes());
    r.ReadFrames(0, r.size(), all.data());
    EXPECT_EQ(all, f.rgb);
  }
}

TEST(FlightTest, ReadsAnyWindowLazily) {
  const fs::path path = testing::TestDir("flight-window") / "f.h5";
  const SampleFlight f = MakeSampleFlight(30, 8, 10, true);
  WriteSampleFlight(path, f);
  const FlightReader r(path);
  std::vector<uint8_t> window(5 * r.frame_bytes());
  r.ReadFrames(17, 5, window.data());
  EXPECT_TRUE(std::equal(window.begin(), window.end(), f.rgb.begin() + 17 * long(r.frame_bytes())));
  EXPECT_THROW(r.ReadFrames(28, 5, window.data()), DataError);
}

long ResidentKiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 12, '\n');
  }
  return -1;
}

// A 10,000-frame flight (144 MB of pixels) opens and serves a window without being loaded.
TEST(FlightTest, LargeFlightIsNotLoadedWhole) {
  const fs::path path = testing::TestDir("flight-large") / "large.h5";
  constexpr size_t kFrames = 10000;
  constexpr int kH = 60, kW = 80;
  {
    FlightWriter::Options o;
    o.height = kH;
    o.width = kW;
    o.compression_level = 1;
    FlightWriter w(path, o);
    std::vector<uint8_t> frame(size_t(kH) * kW * 3);
    const float zeros[4] = {0, 0, 0, 0};
    for (size_t n = 0; n < kFrames; ++n) {
      std::fill(frame.begin(), frame.end(), static_cast<uint8_t>(n));
      w.Append(frame.data(), double(n) * 0.1, zeros, zeros);
    }
    w.Finish();
  }
  const long before = ResidentKiB();
  const FlightReader r(path);
  std::vector<uint8_t> window(10 * r.frame_bytes());
  r.ReadFrames(7000, 10, window.data());
  const long grown_kib = ResidentKiB() - before;
  EXPECT_EQ(window[0], static_cast<uint8_t>(7000));
  EXPECT_EQ(window.back(), static_cast<uint8_t>(7009));
  EXPECT_LT(grown_kib, 16 * 1024) << "opening + one window grew RSS by " << grown_kib << " KiB";
}

TEST(FlightTest, OneReaderServesManyThreads) {
  const fs::path path = testing::TestDir("flight-threads") / "f.h5";
  const SampleFlight f = MakeSampleFlight(40, 16, 24, false);
  WriteSampleFlight(path, f);
  const FlightReader r(path);
  std::vector<int> mismatches(4, 0);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng{static_cast<unsigned>(t)};
      std::vector<uint8_t> buf(4 * r.frame_bytes());
      for (int k = 0; k < 200; ++k) {
        const size_t first = rng() % 37;
        r.ReadFrames(first, 4, buf.data());
        if (!std::equal(buf.begin(), buf.end(), f.rgb.begin() + long(first * r.frame_bytes()))) {
          ++mismatches[size_t(t)];
        }
      }
    });
  }
  for (auto& th : threads) th.join();
  EXPECT_EQ(mismatches, std::vector<int>(4, 0));
}

// h5py, with no custom code, reads what the C++ writer wrote, while a C++ reader holds the file
// open (two processes on one file).
TEST(FlightTest, PlainH5pyReadsTheFile) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "/usr/bin/python3 with h5py not installed (tools/install-deps.sh)";
  const fs::path dir = testing::TestDir("flight-h5py");
  const SampleFlight f = MakeSampleFlight(9, 6, 7, true);
  WriteSampleFlight(dir / "f.h5", f);
  nlohmann::json expected;
  expected["timestamps"] = f.tracks.timestamps;
  expected["action_names"] = f.tracks.action_names;
  expected["groundtruth_columns"] = f.tracks.groundtruth_columns;
  const auto rows = [](const RowMatrixXf& m) {
    std::vector<std::vector<float>> out(size_t(m.rows()));
    for (Eigen::Index r = 0; r < m.rows(); ++r) out[size_t(r)].assign(m.row(r).data(), m.row(r).data() + m.cols());
    return out;
  };
  expected["actions"] = rows(f.tracks.actions);
  expected["odometry"] = rows(f.tracks.odometry);
  expected["groundtruth"] = rows(f.tracks.groundtruth);
  expected["shape"] = {f.size(), f.height, f.width, 3};
  std::ofstream(dir / "expected.json") << expected.dump();
  std::ofstream(dir / "expected_rgb.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(f.rgb.data()), std::streamsize(f.rgb.size()));

  const FlightReader held_open(dir / "f.h5");
  const auto result = testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/read_flight.py " +
                                          (dir / "f.h5").string() + " " + dir.string());
  EXPECT_EQ(result.status, 0) << result.output;
  EXPECT_NE(result.output.find("flight ok"), std::string::npos) << result.output;
}

// And the other way round: a flight another tool wrote with h5py opens in C++.
TEST(FlightTest, ReadsWhatH5pyWrote) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "/usr/bin/python3 with h5py not installed (tools/install-deps.sh)";
  const fs::path path = testing::TestDir("flight-from-h5py") / "f.h5";
  const auto result =
      testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/write_flight.py " + path.string());
  ASSERT_EQ(result.status, 0) << result.output;
  const FlightReader r(path);
  EXPECT_EQ(r.size(), 5u);
  EXPECT_EQ(r.tracks().action_names, DefaultActionNames());
  EXPECT_FLOAT_EQ(r.tracks().odometry(4, 3), 19.0f);
  EXPECT_DOUBLE_EQ(r.tracks().timestamps[2], 5.2);
  std::vector<uint8_t> frame(r.frame_bytes());
  r.ReadFrames(3, 1, frame.data());
  EXPECT_EQ(frame[0], static_cast<uint8_t>((3 * 6 * 8 * 3) % 251));
  EXPECT_FALSE(r.tracks().has_groundtruth());
}

// A flight without checksums (h5py's default file format) whose global heap is damaged: the size
// of its first object, all ones, makes libhdf5 1.10.8 segfault in H5HG_read (or abort in free(),
// depending on the heap it lands in). The reader's probe
// in a child process turns that into a DataError naming the file; this process lives on.
TEST(FlightTest, DamageThatCrashesLibhdf5IsAnErrorNotACrash) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "/usr/bin/python3 with h5py not installed (tools/install-deps.sh)";
  const fs::path dir = testing::TestDir("flight-probe");
  const auto result =
      testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/write_flight.py " + (dir / "f.h5").string());
  ASSERT_EQ(result.status, 0) << result.output;
  EXPECT_FALSE(HasChecksummedSuperblock(dir / "f.h5"));
  EXPECT_NO_THROW(FlightReader r(dir / "f.h5"));  // intact, it passes the probe
  std::ifstream in(dir / "f.h5", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t heap = bytes.find("GCOL");
  ASSERT_NE(heap, std::string::npos) << "h5py keeps variable-length strings in the global heap";
  bytes[heap + 25] = char(bytes[heap + 25] ^ 0xff);  // object 1's size: its second byte
  std::ofstream(dir / "crash.h5", std::ios::binary) << bytes;
  const std::string m = testing::ErrorOf<DataError>([&] { FlightReader r(dir / "crash.h5"); });
  testing::ExpectOneLineWith(
      m, {(dir / "crash.h5").string() + ": libhdf5 crashed reading it (", "its HDF5 structure is damaged"});
  // An app says it in one line too: what the child's libraries print as it dies (glibc's
  // "free(): invalid size" on some heaps) does not reach the app's stderr.
  const auto run = testing::RunCommand(std::string(LSLAM_APP_DIR) + "/lslam-run --view-cells template --flight " +
                                       (dir / "crash.h5").string() + " --out " + (dir / "out").string());
  EXPECT_EQ(run.status, 3) << run.output;
  testing::ExpectOneLineWith(run.output.substr(0, run.output.find_last_not_of('\n') + 1),
                             {"lslam-run: error: ", "libhdf5 crashed reading it"});
  WriteSampleFlight(dir / "ours.h5", MakeSampleFlight(3, 4, 4, false));
  EXPECT_TRUE(HasChecksummedSuperblock(dir / "ours.h5")) << "latentslam's own flights are checksummed";
}

// The same heap, object 1's size complemented in its first byte: libhdf5 1.10.8 loops forever
// (found by complementing each byte of h5py's heap, each read in its own process). The probe's
// limit follows the file's size, seconds for a small one, and the message says it.
TEST(FlightTest, DamageThatHangsLibhdf5IsRefusedWithinTheFilesLimit) {
  const std::string python = testing::PythonWithH5py();
  if (python.empty()) GTEST_SKIP() << "/usr/bin/python3 with h5py not installed (tools/install-deps.sh)";
  if (std::getenv("LSLAM_FLIGHT_PROBE_SECONDS") != nullptr) GTEST_SKIP() << "LSLAM_FLIGHT_PROBE_SECONDS sets the limit";
  const fs::path dir = testing::TestDir("flight-probe-hang");
  const auto result =
      testing::RunCommand(python + " " + LSLAM_SOURCE_DIR + "/tests/python/write_flight.py " + (dir / "f.h5").string());
  ASSERT_EQ(result.status, 0) << result.output;
  std::ifstream in(dir / "f.h5", std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t heap = bytes.find("GCOL");
  ASSERT_NE(heap, std::string::npos);
  bytes[heap + 24] = char(bytes[heap + 24] ^ 0xff);
  std::ofstream(dir / "hang.h5", std::ios::binary) << bytes;
  const double limit = TrialReadSeconds(double(bytes.size()));
  EXPECT_LT(limit, 6.0) << "a " << bytes.size() << "-byte file waits seconds, not a minute";
  EXPECT_GT(TrialReadSeconds(1e9), 200.0) << "a big file gets the time to be read";
  char said[120];
  std::snprintf(said, sizeof said, "within %.1f s (the limit for its %.2f MB: 5 s + 1 s per 4 MB)", limit,
                double(bytes.size()) / 1e6);
  const std::string m = testing::ErrorOf<DataError>([&] { FlightReader r(dir / "hang.h5"); });
  testing::ExpectOneLineWith(
      m, {(dir / "hang.h5").string() + ": libhdf5 did not finish reading it " + said, "its HDF5 structure is damaged"});
}

// Flights carry HDF5 checksums (Fletcher-32 on every dataset's chunks, checksummed object
// headers): one flipped bit in a frame, in the odometry, or in an object header is refused with
// the file's name, never read as other numbers.
TEST(FlightTest, ChecksumsRefuseDamagedDataAndMetadata) {
  const fs::path dir = testing::TestDir("flight-checksums");
  const SampleFlight f = MakeSampleFlight(6, 8, 8, true);
  WriteSampleFlight(dir / "f.h5", f, /*compression_level=*/0);  // raw bytes, so they can be found
  std::ifstream in(dir / "f.h5", std::ios::binary);
  const std::string intact((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::string odometry;
  for (int c = 0; c < 4; ++c) {
    const float v = f.tracks.odometry(1, c);
    odometry.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  const std::string frame(f.rgb.begin() + 2 * 192, f.rgb.begin() + 3 * 192);  // frame 2, 8x8x3
  const auto flipped_at = [&](size_t at, const std::string& name) {
    std::string bytes = intact;
    bytes[at] = char(bytes[at] ^ 0x08);
    const fs::path p = dir / name;
    std::ofstream(p, std::ios::binary) << bytes;
    return p;
  };
  const size_t at_odometry = intact.find(odometry), at_frame = intact.find(frame), at_header = intact.find("OHDR", 100);
  ASSERT_NE(at_odometry, std::string::npos);
  ASSERT_NE(at_frame, std::string::npos);
  ASSERT_NE(at_header, std::string::npos);
  const fs::path odo = flipped_at(at_odometry + 5, "odometry.h5");
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { FlightReader r(odo); }), {odo.string()});
  const fs::path header = flipped_at(at_header + 12, "header.h5");
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { FlightReader r(header); }), {header.string()});
  const fs::path pixels = flipped_at(at_frame + 7, "frame.h5");
  const FlightReader r(pixels);  // the frames are read lazily: the damage shows on reading frame 2
  std::vector<uint8_t> buffer(r.frame_bytes());
  EXPECT_NO_THROW(r.ReadFrames(1, 1, buffer.data()));
  testing::ExpectOneLineWith(testing::ErrorOf<DataError>([&] { r.ReadFrames(2, 1, buffer.data()); }),
                             {pixels.string()});
}

TEST(FlightTest, WriterLeavesNothingUntilFinish) {
  const fs::path dir = testing::TestDir("flight-atomic");
  const SampleFlight f = MakeSampleFlight(3, 4, 4, false);
  {
    FlightWriter::Options o;
    o.height = 4;
    o.width = 4;
    FlightWriter w(dir / "f.h5", o);
    w.Append(f.rgb.data(), 0.0, f.tracks.actions.row(0).data(), f.tracks.odometry.row(0).data());
    EXPECT_FALSE(fs::exists(dir / "f.h5"));
  }  // destroyed without Finish
  EXPECT_TRUE(fs::is_empty(dir)) << "the temporary file was left behind";
  {
    FlightWriter::Options o;
    o.height = 4;
    o.width = 4;
    FlightWriter w(dir / "empty.h5", o);
    EXPECT_THROW(w.Finish(), std::runtime_error);  // zero frames is not a flight
  }
  EXPECT_TRUE(fs::is_empty(dir));
}

// ---------------------------------------------------------------------------------------------
// Every way a flight can be bad gives one message naming the file, the dataset and the problem.

struct BadCase {
  std::string name;
  std::function<void(const fs::path&)> damage;
  std::vector<std::string> message_parts;
};

void PrintTo(const BadCase& c, std::ostream* os) { *os << c.name; }

class BadFlightTest : public ::testing::TestWithParam<BadCase> {};

TEST_P(BadFlightTest, NamesFileDatasetAndProblem) {
  const BadCase& c = GetParam();
  const fs::path path = testing::TestDir("bad-" + c.name) / "bad.h5";
  WriteSampleFlight(path, MakeSampleFlight(6, 4, 5, true));
  c.damage(path);
  try {
    FlightReader reader(path);
    FAIL() << "opened a bad flight (" << c.name << ")";
  } catch (const DataError& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind(path.string() + ": ", 0), 0u) << msg;
    for (const auto& part : c.message_parts) EXPECT_NE(msg.find(part), std::string::npos) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line expected: " << msg;
  }
}

const auto kF32 = (long long)H5T_IEEE_F32LE;
const auto kF64 = (long long)H5T_IEEE_F64LE;

std::vector<double> Ramp(size_t n, double step = 1.0) {
  std::vector<double> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = double(i) * step;
  return v;
}

INSTANTIATE_TEST_SUITE_P(
    AllCases, BadFlightTest,
    ::testing::Values(
        BadCase{
            "missing_rgb", [](auto& p) { testing::DeleteLink(p, "/camera/rgb"); }, {"/camera/rgb", "missing dataset"}},
        BadCase{"missing_camera_group",
                [](auto& p) { testing::DeleteLink(p, "/camera"); },
                {"/camera/rgb", "missing dataset"}},
        BadCase{"missing_odometry",
                [](auto& p) { testing::DeleteLink(p, "/odometry/pose"); },
                {"/odometry/pose", "missing dataset"}},
        BadCase{"missing_action", [](auto& p) { testing::DeleteLink(p, "/action"); }, {"/action", "missing dataset"}},
        BadCase{"action_float64",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/action", kF64, {6, 4}, Ramp(24));
                },
                {"/action", "expected float32, got float64"}},
        BadCase{"rgb_int16",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/rgb", (long long)H5T_STD_I16LE, {6, 4, 5, 3}, {});
                },
                {"/camera/rgb", "expected uint8, got int16"}},
        BadCase{"odometry_rank1",
                [](auto& p) { testing::ReplaceDataset(p, "/odometry/pose", kF32, {24}, Ramp(24)); },
                {"/odometry/pose", "expected rank 2, got rank 1"}},
        BadCase{"odometry_3_columns",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/odometry/pose", kF32, {6, 3}, Ramp(18));
                },
                {"/odometry/pose", "expected 4 columns"}},
        BadCase{"rgb_4_channels",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/rgb", (long long)H5T_STD_U8LE, {6, 4, 5, 4}, {});
                },
                {"/camera/rgb", "expected 3 colour channels"}},
        BadCase{"timestamps_short",
                [](auto& p) { testing::ReplaceDataset(p, "/camera/timestamp", kF64, {5}, Ramp(5)); },
                {"/camera/timestamp", "has 5 rows but /camera/rgb has 6 frames"}},
        BadCase{"timestamps_repeat",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/timestamp", kF64, {6}, {0, 0.1, 0.2, 0.2, 0.4, 0.5});
                },
                {"/camera/timestamp", "not strictly increasing at frame 3"}},
        BadCase{"odometry_nan",
                [](auto& p) {
                  auto v = Ramp(24, 0.1);
                  v[9] = std::nan("");
                  testing::ReplaceDataset(p, "/odometry/pose", kF32, {6, 4}, v);
                },
                {"/odometry/pose", "non-finite value", "row 2, column 1"}},
        BadCase{"action_inf",
                [](auto& p) {
                  auto v = Ramp(24, 0.1);
                  v[23] = INFINITY;
                  testing::ReplaceDataset(p, "/action", kF32, {6, 4}, v);
                  testing::SetStringAttribute(p, "/action", "names", {"yaw", "pitch", "roll", "thrust"});
                },
                {"/action", "non-finite value", "row 5, column 3"}},
        BadCase{"zero_frames",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/rgb", (long long)H5T_STD_U8LE, {0, 4, 5, 3}, {});
                },
                {"/camera/rgb", "zero frames"}},
        BadCase{"action_names_count",
                [](auto& p) {
                  testing::SetStringAttribute(p, "/action", "names", {"yaw", "pitch"});
                },
                {"/action attribute 'names'", "names 2 columns but the dataset has 4"}},
        BadCase{"action_names_not_utf8",  // they end up in JSON outputs, which must stay valid
                [](auto& p) {
                  testing::SetStringAttribute(p, "/action", "names", {"yaw", "pi\xfftch", "roll", "thrust"});
                },
                {"/action attribute 'names'", "holds an empty or non-UTF-8 name"}},
        BadCase{"action_too_many_columns",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/action", kF32, {6, 65}, Ramp(6 * 65));
                },
                {"/action", "has 65 columns, over the 64"}},
        BadCase{"action_names_missing",
                [](auto& p) { testing::DeleteAttribute(p, "/action", "names"); },
                {"/action attribute 'names'", "missing"}},
        BadCase{"groundtruth_3_columns",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/groundtruth/pose", kF32, {6, 3}, Ramp(18));
                },
                {"/groundtruth/pose", "expected at least 4 columns"}},
        BadCase{"rgb_oversize",  // declared only: the file stays small, reading it would take 48 GB
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/rgb", (long long)H5T_STD_U8LE, {6, 20000, 20000, 3}, {});
                },
                {"/camera/rgb", "image size [6, 20000, 20000, 3]", "over the 4096 pixels per side"}},
        BadCase{"rgb_too_many_frames",
                [](auto& p) {
                  testing::ReplaceDataset(p, "/camera/rgb", (long long)H5T_STD_U8LE, {20000000, 4, 5, 3}, {});
                },
                {"/camera/rgb", "20000000 frames is over the 10000000"}},
        BadCase{"wrong_format",
                [](auto& p) { testing::SetStringAttribute(p, "/", "format", {"something-else"}); },
                {"attribute /format", "expected \"lslam-flight\""}},
        BadCase{"format_empty",  // once an HDF5 exception that aborted the app
                [](auto& p) { testing::SetStringAttribute(p, "/", "format", {""}); },
                {"attribute /format", "expected \"lslam-flight\", got \"\""}},
        BadCase{"format_not_text",  // quoted in the message as printable characters, never raw bytes
                [](auto& p) { testing::SetStringAttribute(p, "/", "format", {"\x93slam-flight"}); },
                {"attribute /format", "got \"?slam-flight\""}},
        BadCase{"wrong_version",
                [](auto& p) { testing::SetIntAttribute(p, "/", "version", 7); },
                {"attribute /version", "unsupported version 7"}},
        BadCase{"truncated", [](auto& p) { testing::Truncate(p, 0.5); }, {"truncated or damaged"}},
        BadCase{
            "not_hdf5", [](auto& p) { std::ofstream(p, std::ios::trunc) << "x,y,z\n1,2,3\n"; }, {"not an HDF5 file"}},
        BadCase{"missing_file", [](auto& p) { fs::remove(p); }, {"does not exist"}}),
    [](const ::testing::TestParamInfo<BadCase>& p) { return p.param.name; });

}  // namespace
}  // namespace lslam
