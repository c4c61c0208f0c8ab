#include "latentslam/import/timed_tracks.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam {

CameraAttitude CameraAttitudeOf(const Eigen::Quaterniond& world_from_camera) {
  const Eigen::Matrix3d r = world_from_camera.normalized().toRotationMatrix();
  const Eigen::Vector3d forward = r.col(2), left = -r.col(0), up = -r.col(1);
  const double horizontal = forward.head<2>().norm();
  CameraAttitude a;
  a.pitch = std::atan2(forward.z(), horizontal);
  if (horizontal < kNearVerticalAxis) {
    const Eigen::Vector3d top = forward.z() < 0 ? up : Eigen::Vector3d(-up);
    a.yaw = std::atan2(top.y(), top.x());
    return a;
  }
  a.yaw = std::atan2(forward.y(), forward.x());
  // The camera unrolled at this heading and pitch: left level, up = forward x left.
  const Eigen::Vector3d level_left(-std::sin(a.yaw), std::cos(a.yaw), 0), level_up = forward.cross(level_left);
  a.roll = std::atan2(left.dot(level_up), left.dot(level_left));
  return a;
}

void SetGroundTruthPoses(TimedTracks& tracks, const std::vector<PoseSample>& poses) {
  const long n = long(poses.size());
  tracks.groundtruth_columns = DefaultGroundTruthColumns();
  tracks.groundtruth.t.clear();
  tracks.groundtruth.values.resize(n, 6);
  for (long i = 0; i < n; ++i) {
    const PoseSample& p = poses[size_t(i)];
    const CameraAttitude a = CameraAttitudeOf(Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz));
    tracks.groundtruth.t.push_back(p.t);
    tracks.groundtruth.values.row(i) << float(p.x), float(p.y), float(p.z), float(a.yaw), float(a.roll), float(a.pitch);
  }
  tracks.odometry.t = tracks.groundtruth.t;
  tracks.odometry.values = tracks.groundtruth.values.leftCols(4);
}

std::vector<IndexRow> ReadIndex(const std::filesystem::path& file, char separator, size_t columns) {
  std::ifstream in(file);
  if (!in) throw DataError(file.string() + ": cannot be opened");
  std::vector<IndexRow> rows;
  size_t n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    const size_t start = line.find_first_not_of(" \t\r");
    if (start == std::string::npos || line[start] == '#') continue;
    IndexRow row;
    row.line = n;
    std::istringstream fields(line);
    for (std::string f; separator == ' ' ? bool(fields >> f) : bool(std::getline(fields, f, separator));) {
      const size_t a = f.find_first_not_of(" \t\r"), b = f.find_last_not_of(" \t\r");
      row.fields.push_back(a == std::string::npos ? std::string() : f.substr(a, b - a + 1));
    }
    if (row.fields.size() < columns) {
      throw DataError(
          fmt::format("{}: line {}: {} fields, expected at least {}", file.string(), n, row.fields.size(), columns));
    }
    rows.push_back(std::move(row));
  }
  if (in.bad()) throw DataError(file.string() + ": cannot be read");
  if (rows.empty()) throw DataError(file.string() + ": no rows");
  return rows;
}

double IndexNumber(const std::filesystem::path& file, const IndexRow& row, size_t i, const char* column) {
  const std::string& f = row.fields.at(i);
  char* end = nullptr;
  const double v = std::strtod(f.c_str(), &end);
  if (f.empty() || end != f.c_str() + f.size() || !std::isfinite(v)) {
    throw DataError(
        fmt::format("{}: line {}: {}: '{}' is not a number", file.string(), row.line, column, Printable(f)));
  }
  return v;
}

int64_t IndexInteger(const std::filesystem::path& file, const IndexRow& row, size_t i, const char* column) {
  const std::string& f = row.fields.at(i);
  int64_t v = 0;
  const auto [end, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
  if (f.empty() || ec != std::errc() || end != f.data() + f.size()) {
    throw DataError(
        fmt::format("{}: line {}: {}: '{}' is not an integer", file.string(), row.line, column, Printable(f)));
  }
  return v;
}

PoseSample IndexPose(const std::filesystem::path& file, const IndexRow& row, double t, bool w_first) {
  static constexpr const char* kWxyz[] = {"x", "y", "z", "qw", "qx", "qy", "qz"};
  static constexpr const char* kXyzw[] = {"x", "y", "z", "qx", "qy", "qz", "qw"};
  const char* const* names = w_first ? kWxyz : kXyzw;
  double v[7];
  for (size_t i = 0; i < 7; ++i) v[i] = IndexNumber(file, row, i + 1, names[i]);
  PoseSample p;
  p.t = t;
  p.x = v[0], p.y = v[1], p.z = v[2];
  if (w_first) {
    p.qw = v[3], p.qx = v[4], p.qy = v[5], p.qz = v[6];
  } else {
    p.qx = v[3], p.qy = v[4], p.qz = v[5], p.qw = v[6];
  }
  return p;
}

}  // namespace lslam
