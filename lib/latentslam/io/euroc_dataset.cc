#include "latentslam/io/euroc_dataset.h"

#include <fmt/format.h>

#include "latentslam/util/errors.h"

namespace lslam {

namespace fs = std::filesystem;

DatasetRecording ReadEurocDataset(const fs::path& root, const std::string& camera) {
  const fs::path mav0 = fs::exists(root / "mav0") ? root / "mav0" : root;
  const fs::path cam_csv = mav0 / camera / "data.csv", gt_csv = mav0 / "state_groundtruth_estimate0" / "data.csv";
  for (const auto& f : {cam_csv, gt_csv}) {
    if (!fs::exists(f)) throw DataError(f.string() + ": not found (an EuRoC ASL folder holds mav0/" + camera + "/data.csv and mav0/state_groundtruth_estimate0/data.csv)");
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
  std::vector<PoseSample> poses;
  for (const auto& row : ReadIndex(gt_csv, ',', 8)) {
    poses.push_back(IndexPose(gt_csv, row, double(IndexInteger(gt_csv, row, 0, "timestamp [ns]") - t0) * 1e-9, true));
  }
  SetGroundTruthPoses(d.tracks, poses);
  return d;
}

}  // namespace lslam
