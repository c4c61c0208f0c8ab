// What a recording says about the flight besides its images, each at its own times (a flight
// controller's log, a dataset's pose files): odometry, commands and ground truth, before they
// are resampled to the frames' times (io/flight_import.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "latentslam/io/flight.h"

namespace lslam {

// Rows of values at increasing times (seconds on the recording's clock).
struct TimedSeries {
  std::vector<double> t;
  RowMatrixXf values;  // [t.size(), columns]
  bool empty() const { return t.empty(); }
};

struct TimedTracks {
  std::string source;                      // the recording, for messages ("<file> (vehicle_local_position)")
  TimedSeries odometry;                    // x, y, z (m, z up), yaw (rad, from x towards y)
  std::vector<double> odometry_resets;     // times at which the odometry was reset (a jump, not motion)
  std::vector<std::string> action_names;   // empty: no commands
  TimedSeries actions;
  std::vector<std::string> groundtruth_columns;  // empty: no ground truth
  TimedSeries groundtruth;
};

// A dataset's ground-truth poses: position and unit quaternion (w, x, y, z) at times t.
struct PoseSample {
  double t = 0;
  double x = 0, y = 0, z = 0;
  double qw = 1, qx = 0, qy = 0, qz = 0;
};
// Sets the ground truth (x, y, z, yaw, roll, pitch: Z-Y-X angles) from `poses` and, since such
// datasets carry no odometry, the odometry (x, y, z, yaw) to the same poses; the importer says so.
void SetGroundTruthPoses(TimedTracks& tracks, const std::vector<PoseSample>& poses);

// A dataset as listed by its text files: the camera's images with their times, and its tracks
// (all on one clock: seconds since the first image).
struct DatasetRecording {
  std::vector<std::filesystem::path> images;
  std::vector<double> times;
  TimedTracks tracks;
};

// The rows of a dataset's text index: fields split at `separator` (at white space when it is
// ' '), trimmed; blank lines and lines starting with '#' skipped. Throws DataError naming the
// file when it cannot be read, and (with `columns` > 0) a row with fewer fields, naming the line.
struct IndexRow {
  size_t line = 0;
  std::vector<std::string> fields;
};
std::vector<IndexRow> ReadIndex(const std::filesystem::path& file, char separator, size_t columns);

// A field as a number (DataError "<file>: line L: <column>: ..." when it is not one).
double IndexNumber(const std::filesystem::path& file, const IndexRow& row, size_t i, const char* column);
int64_t IndexInteger(const std::filesystem::path& file, const IndexRow& row, size_t i, const char* column);
// A pose from fields 1-7 of a row: position x y z, then the quaternion w x y z (`w_first`, as
// EuRoC stores it) or x y z w (as TUM does); `t` is the row's time.
PoseSample IndexPose(const std::filesystem::path& file, const IndexRow& row, double t, bool w_first);

}  // namespace lslam
