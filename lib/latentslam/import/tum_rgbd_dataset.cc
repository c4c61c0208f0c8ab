#include "latentslam/import/tum_rgbd_dataset.h"

#include <fmt/format.h>

#include "latentslam/util/errors.h"

namespace lslam {

namespace fs = std::filesystem;

DatasetRecording ReadTumRgbdDataset(const fs::path& root) {
  const fs::path rgb = root / "rgb.txt", gt = root / "groundtruth.txt";
  for (const auto& f : {rgb, gt}) {
    if (!fs::exists(f))
      throw DataError(f.string() + ": not found (a TUM RGB-D sequence holds rgb.txt and groundtruth.txt)");
  }
  DatasetRecording d;
  d.tracks.source = gt.string();
  const auto images = ReadIndex(rgb, ' ', 2);
  const double t0 = IndexNumber(rgb, images.front(), 0, "timestamp");
  for (const auto& row : images) {
    const double t = IndexNumber(rgb, row, 0, "timestamp") - t0;
    if (!d.times.empty() && t <= d.times.back()) {
      throw DataError(
          fmt::format("{}: line {}: timestamp {} does not increase", rgb.string(), row.line, row.fields[0]));
    }
    d.times.push_back(t);
    d.images.push_back(root / row.fields[1]);
  }
  std::vector<PoseSample> poses;
  for (const auto& row : ReadIndex(gt, ' ', 8)) {
    poses.push_back(IndexPose(gt, row, IndexNumber(gt, row, 0, "timestamp") - t0, false));
  }
  SetGroundTruthPoses(d.tracks, poses);
  return d;
}

}  // namespace lslam
