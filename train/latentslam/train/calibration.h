// lslam-train calibrate: a model's view-cell threshold and uncertainty limit chosen on tuning
// flights by the rule of lib/latentslam/eval/view_cell_calibration.h, written into a copy of the
// model (its metadata's "calibration", under the model's checksum). The descriptors are the
// onboard ones: the exported posterior run as a filter (infer::PosteriorFilter) over each flight,
// with its commands (zeros where the flight has none, or other ones than the model's).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "latentslam/eval/view_cell_calibration.h"

namespace lslam::train {

// Throws DataError naming the file when a flight or the model cannot be read, or when no flight
// has ground truth with a revisit (the threshold needs one). Writes `out` atomically.
ViewCellCalibration CalibrateModel(const std::filesystem::path& model, const std::vector<std::string>& flights,
                                   const CalibrationRule& rule, const EvalOptions& eval,
                                   const std::filesystem::path& out);

}  // namespace lslam::train
