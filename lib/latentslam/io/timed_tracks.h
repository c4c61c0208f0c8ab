// What a recording says about the flight besides its images, each at its own times (a flight
// controller's log, a dataset's pose files): odometry, commands and ground truth, before they
// are resampled to the frames' times (io/flight_import.h).
#pragma once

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

}  // namespace lslam
