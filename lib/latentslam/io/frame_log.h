// frames.jsonl, lslam-run's per-frame log (docs/runtime.md): one JSON object per line with the
// frame's view cell, its nearest older cell and distance, its experience, loop closure and
// odometry flags, and the per-stage latency. The writer streams rows to a temporary file that
// Commit() renames into place (an unfinished log leaves no file); the reader parses it back for
// lslam-eval. Every key is spelled here only.
#pragma once

#include <cstdint>
#include <filesystem>
#include <limits>
#include <vector>

#include "latentslam/slam/slam_runtime.h"
#include "latentslam/util/atomic_file.h"

namespace lslam {

struct FrameLogRow {
  int64_t frame = -1;
  double timestamp = 0;
  int view_cell = -1;
  bool new_cell = false;
  int best_cell = -1;                                         // -1: there was no cell yet
  double distance = std::numeric_limits<double>::infinity();  // to best_cell
  int experience = -1;
  Pose2 offset;  // odometry since the experience, in its frame (0 in older logs)
  bool new_experience = false;
  bool loop_closure = false;
  bool refused_closure = false;  // the odometry gate refused a closure here
  bool odometry_bridged = false;
  bool odometry_reset = false;
};

class FrameLogWriter {
 public:
  // Without Commit() the temporary file is removed.
  explicit FrameLogWriter(const std::filesystem::path& path) : file_(path) {}

  void Add(int64_t frame, double timestamp, const FrameResult& result);
  void Commit() { file_.Commit(); }

 private:
  StreamedFile file_;
};

// Throws DataError naming the file and line when it is missing or a line is not a row.
std::vector<FrameLogRow> ReadFrameLog(const std::filesystem::path& path);

}  // namespace lslam
