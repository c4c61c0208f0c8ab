#pragma once

#include <memory>
#include <optional>
#include <string>

#include "latentslam/slam/frame_source.h"

namespace lslam {

// A flight file (docs/flight-format.md): frames, timestamps, actions, odometry and ground truth
// when the flight has it. Frames are read from disk one per Next(). The frame rate is the
// median of the timestamp intervals. Throws DataError as FlightReader does.
std::unique_ptr<FrameSource> OpenFlightSource(const std::string& h5);

}  // namespace lslam
