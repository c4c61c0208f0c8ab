#pragma once

#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "latentslam/slam/frame_source.h"

namespace lslam {

// The .png/.jpg/.jpeg files of a folder in natural name order (frame2 before frame10), all of
// one size (DataError naming the file otherwise). Each is decoded with libpng or libjpeg and
// refused (DataError naming it) on any error of theirs and on libjpeg's warnings: a PNG's CRCs up
// to its IEND chunk, a JPEG's premature end or corrupt data (libpng's warnings, about well-formed
// ancillary chunks, are ignored); a side above kMaxFrameSide is refused from the
// header, before decoding. (EXIF orientation is not applied.) `odometry_csv` ("" for none) gives each image
// a pose: a header row naming the columns, at least x, y, yaw, or instead vx, vy, vyaw for
// body-frame velocities (m/s, m/s, rad/s; then frame.velocity is set) (optional z, timestamp or time,
// frame; others are ignored), then one row per image. A `frame` column must count up by one
// from its first value; timestamps must increase strictly and then set the frame rate (the
// median interval), else timestamps are index / fps. A problem with the CSV is a DataError
// naming the file, the line and the column.
std::unique_ptr<FrameSource> OpenImageFolderSource(const std::string& dir, const std::string& odometry_csv,
                                                   double fps = 10);

// The images a dataset's index lists, with their times (seconds, increasing), named `label` in
// messages; the same checks as a folder's.
std::unique_ptr<FrameSource> OpenImageListSource(const std::string& label, std::vector<std::filesystem::path> files,
                                                 std::vector<double> timestamps);

}  // namespace lslam
