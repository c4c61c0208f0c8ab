// EuRoC MAV datasets in the ASL layout (Burri et al., "The EuRoC micro aerial vehicle datasets",
// IJRR 2016): mav0/<camera>/data.csv ("#timestamp [ns],filename") with the images in
// mav0/<camera>/data/, and mav0/state_groundtruth_estimate0/data.csv (timestamp [ns], position
// x y z [m], quaternion w x y z, then velocities and biases, ignored).
#pragma once

#include <filesystem>
#include <string>

#include "latentslam/io/timed_tracks.h"

namespace lslam {

// `root` is the sequence folder (holding mav0/) or mav0 itself. Times are seconds since the
// first image's nanosecond timestamp; the ground truth keeps its own times (the importer
// resamples it to the frames). The datasets have no odometry: the ground truth stands in for it.
// Throws DataError naming the file, the line and the problem (a missing file, a malformed row,
// timestamps that do not increase).
DatasetRecording ReadEurocDataset(const std::filesystem::path& root, const std::string& camera = "cam0");

}  // namespace lslam
