// A real synthetic lab flight for tests of the runtime and its outputs: the `tiny` preset
// (64 x 48, a loop around rack row 2 with look-alike aisles), with odometry resets made frequent
// (8 a minute, at least 20 s apart) so that 300 frames have some, rendered once per test process
// into its scratch folder.
#pragma once

#include <filesystem>
#include <string>

namespace lslam::testing {

// The path of the tiny lab flight with `frames` frames (written on first use).
std::filesystem::path TinyLabFlight(int frames = 300);

// Frames that fly the tiny loop (36 m) more than once: 300 frames cover 21 m of it and revisit
// nothing; by 600 the flight is back over its first lap, where the view cells close real loops.
inline constexpr int kTinyLabTwoLaps = 600;

}  // namespace lslam::testing
