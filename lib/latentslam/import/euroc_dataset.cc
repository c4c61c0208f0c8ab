#include "latentslam/import/euroc_dataset.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "latentslam/util/errors.h"
#include "latentslam/util/utf8.h"

namespace lslam {

namespace fs = std::filesystem;

Eigen::Quaterniond ReadEurocCameraRotation(const fs::path& sensor_yaml) {
  if (!fs::exists(sensor_yaml)) {
    throw DataError(sensor_yaml.string() + ": not found (the camera's extrinsics T_BS give its heading)");
  }
  std::ifstream in(sensor_yaml);
  if (!in) throw DataError(sensor_yaml.string() + ": cannot be opened");
  std::ostringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  const auto line_of = [&](size_t pos) { return 1 + std::count(text.begin(), text.begin() + long(pos), '\n'); };
  const size_t key = text.find("T_BS:");
  if (key == std::string::npos) throw DataError(sensor_yaml.string() + ": no T_BS (the camera's extrinsics)");
  const size_t data = text.find("data:", key), open = text.find('[', data), close = text.find(']', open);
  if (data == std::string::npos || open == std::string::npos || close == std::string::npos) {
    throw DataError(fmt::format("{}: line {}: T_BS has no 'data: [...]'", sensor_yaml.string(), line_of(key)));
  }
  std::vector<double> v;
  std::istringstream fields(text.substr(open + 1, close - open - 1));
  for (std::string f; std::getline(fields, f, ',');) {
    const size_t a = f.find_first_not_of(" \t\r\n"), b = f.find_last_not_of(" \t\r\n");
    const std::string number = a == std::string::npos ? std::string() : f.substr(a, b - a + 1);
    char* end = nullptr;
    const double x = std::strtod(number.c_str(), &end);
    if (number.empty() || end != number.c_str() + number.size() || !std::isfinite(x)) {
      throw DataError(fmt::format("{}: line {}: T_BS: '{}' is not a number", sensor_yaml.string(), line_of(data),
                                  Printable(number)));
    }
    v.push_back(x);
  }
  if (v.size() != 16) {
    throw DataError(fmt::format("{}: line {}: T_BS: {} numbers, expected 16 (a 4x4 matrix, row by row)",
                                sensor_yaml.string(), line_of(data), v.size()));
  }
  const Eigen::Matrix4d t = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(v.data());
  const Eigen::Matrix3d r = t.topLeftCorner<3, 3>();
  // The published extrinsics are orthonormal to 1e-12; 1e-6 only lets their rounding through.
  const double error = (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (error > 1e-6 || r.determinant() < 0 || t.row(3) != Eigen::RowVector4d(0, 0, 0, 1)) {
    throw DataError(
        fmt::format("{}: line {}: T_BS is not a rigid transform (rotation off orthonormal by {:.3g}, "
                    "determinant {:.6g}, last row {} {} {} {})",
                    sensor_yaml.string(), line_of(data), error, r.determinant(), t(3, 0), t(3, 1), t(3, 2), t(3, 3)));
  }
  return Eigen::Quaterniond(r).normalized();
}

DatasetRecording ReadEurocDataset(const fs::path& root, const std::string& camera) {
  const fs::path mav0 = fs::exists(root / "mav0") ? root / "mav0" : root;
  const fs::path cam_csv = mav0 / camera / "data.csv", gt_csv = mav0 / "state_groundtruth_estimate0" / "data.csv";
  for (const auto& f : {cam_csv, gt_csv}) {
    if (!fs::exists(f))
      throw DataError(f.string() + ": not found (an EuRoC ASL folder holds mav0/" + camera +
                      "/data.csv and mav0/state_groundtruth_estimate0/data.csv)");
  }
  DatasetRecording d;
  d.tracks.source = gt_csv.string();
  const auto images = ReadIndex(cam_csv, ',', 2);
  const int64_t t0 = IndexInteger(cam_csv, images.front(), 0, "timestamp [ns]");
  int64_t previous = t0 - 1;
  for (const auto& row : images) {
    const int64_t ns = IndexInteger(cam_csv, row, 0, "timestamp [ns]");
    if (ns <= previous) {
      throw DataError(fmt::format("{}: line {}: timestamp {} ns does not increase (after {} ns)", cam_csv.string(),
                                  row.line, ns, previous));
    }
    previous = ns;
    d.times.push_back(double(ns - t0) * 1e-9);
    d.images.push_back(mav0 / camera / "data" / row.fields[1]);
  }
  // The ground truth is the body's (IMU's) pose; the camera's attitude is body * T_BS's rotation.
  // Positions stay the body's, as published (cam0 is 7 cm from it).
  const Eigen::Quaterniond body_from_camera = ReadEurocCameraRotation(mav0 / camera / "sensor.yaml");
  std::vector<PoseSample> poses;
  for (const auto& row : ReadIndex(gt_csv, ',', 8)) {
    PoseSample p = IndexPose(gt_csv, row, double(IndexInteger(gt_csv, row, 0, "timestamp [ns]") - t0) * 1e-9, true);
    const Eigen::Quaterniond q = Eigen::Quaterniond(p.qw, p.qx, p.qy, p.qz).normalized() * body_from_camera;
    p.qw = q.w(), p.qx = q.x(), p.qy = q.y(), p.qz = q.z();
    poses.push_back(p);
  }
  SetGroundTruthPoses(d.tracks, poses);
  return d;
}

}  // namespace lslam
