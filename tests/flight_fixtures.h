// Test helpers: deterministic sample flights, and ways to damage them the way real files get
// damaged (a dataset removed, retyped or resized, an attribute wrong, the file truncated).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "latentslam/io/flight.h"

namespace lslam::testing {

// A flight held in memory, as written by WriteSampleFlight.
struct SampleFlight {
  int height = 0, width = 0;
  std::vector<uint8_t> rgb;  // N * H * W * 3
  FlightTracks tracks;
  size_t size() const { return tracks.timestamps.size(); }
};

// Deterministic content: frames are a function of (frame, row, col, channel).
SampleFlight MakeSampleFlight(size_t frames, int height, int width, bool groundtruth);
void WriteSampleFlight(const std::filesystem::path& path, const SampleFlight& flight, int compression_level = 4);

// A fresh, empty directory for one test (and this process).
std::filesystem::path TestDir(const std::string& name);

// Damage an existing file in place.
void DeleteLink(const std::filesystem::path& file, const std::string& name);
// Replaces dataset `name` with one of element type `type` (an H5::PredType id, e.g.
// H5T_NATIVE_DOUBLE) and shape `dims`, filled from `data` (converted from double).
void ReplaceDataset(const std::filesystem::path& file, const std::string& name, long long type,
                    const std::vector<unsigned long long>& dims, const std::vector<double>& data);
void SetStringAttribute(const std::filesystem::path& file, const std::string& object, const std::string& attr,
                        const std::vector<std::string>& values);
void SetIntAttribute(const std::filesystem::path& file, const std::string& object, const std::string& attr, int value);
void DeleteAttribute(const std::filesystem::path& file, const std::string& object, const std::string& attr);
void Truncate(const std::filesystem::path& file, double keep_fraction);

// Runs a shell command; returns its exit status and combined stdout + stderr.
struct CommandResult {
  int status = -1;
  std::string output;
};
CommandResult RunCommand(const std::string& command);

// A loopback TCP port nobody listens on now (the kernel's pick), for tests that start servers.
int FreeTcpPort();

// Debian's python3 with h5py (and torch), or "" when it is not installed.
std::string PythonWithH5py();
// The same with google.protobuf (Debian's python3-protobuf), or "".
std::string PythonWithProtobuf();

// ../shared/data/real beside the project (absent in a user's clone: tests skip).
std::string RealDataDir();
#define LSLAM_SKIP_UNLESS_EXISTS(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "real sample data not found: " << (path)

// A message is one line and names every part.
inline void ExpectOneLineWith(const std::string& message, const std::vector<std::string>& parts) {
  EXPECT_FALSE(message.empty());
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  for (const auto& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message;
}

// Runs `open` and returns the message of the exception of type E it throws ("" if none).
template <class E, class F>
std::string ErrorOf(F&& open) {
  try {
    open();
  } catch (const E& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("wrong exception type: ") + e.what();
  }
  return "";
}

}  // namespace lslam::testing
