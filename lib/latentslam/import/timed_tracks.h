// What a recording says about the flight besides its images, each at its own times (a flight
// controller's log, a dataset's pose files): odometry, commands and ground truth, before they
// are resampled to the frames' times (import/flight_import.h).
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "latentslam/io/flight.h"

namespace lslam {

// Rows of values at increasing times (seconds on the recording's clock).
struct TimedSeries {
  std::vector<double> t;
  RowMatrixXf values;  // [t.size(), columns]
  bool empty() const { return t.empty(); }
};

struct TimedTracks {
  std::string source;                     // the recording, for messages ("<file> (vehicle_local_position)")
  TimedSeries odometry;                   // x, y, z (m, z up), yaw (rad, from x towards y)
  std::vector<double> odometry_resets;    // times at which the odometry was reset (a jump, not motion)
  std::vector<std::string> action_names;  // empty: no commands
  TimedSeries actions;
  std::vector<std::string> groundtruth_columns;  // empty: no ground truth
  TimedSeries groundtruth;
};

// A camera's attitude as a flight stores it, the synthetic flights' angles (synth/renderer.h):
// yaw is the heading, the direction of the optical axis projected on the ground plane,
// counter-clockwise about z from +x; pitch the optical axis's elevation above that plane (looking
// up is positive); roll the turn about the optical axis, right side down positive. Radians.
struct CameraAttitude {
  double yaw = 0, pitch = 0, roll = 0;
};
// Within this (the horizontal part of the unit optical axis: 0.57 degrees of vertical) the
// projection's direction says little: 2e-4 rad of orientation error (TUM's 4-decimal quaternions'
// rounding) turns it by up to 1.2 degrees there, and by more the closer to vertical.
constexpr double kNearVerticalAxis = 0.01;
// `world_from_camera` rotates the camera's optical frame (x right, y down, z forward along the
// optical axis) into the world's (z up). When the optical axis is within kNearVerticalAxis of
// vertical, the heading is that of the image's top (looking down) or its bottom (looking up) and
// roll is 0: the limit of a camera that tilts to vertical without rolling.
CameraAttitude CameraAttitudeOf(const Eigen::Quaterniond& world_from_camera);

// A dataset's ground-truth poses: position and unit quaternion (w, x, y, z) at times t; the
// quaternion is the camera's optical frame in the world (z up), as CameraAttitudeOf takes it.
struct PoseSample {
  double t = 0;
  double x = 0, y = 0, z = 0;
  double qw = 1, qx = 0, qy = 0, qz = 0;
};
// Sets the ground truth (x, y, z, yaw, roll, pitch: CameraAttitudeOf's angles) from `poses` and,
// since such datasets carry no odometry, the odometry (x, y, z, yaw) to the same poses; the
// importer says so.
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
