// Writing a figure: a BGR image encoded as PNG and written atomically (temporary file, rename).
#pragma once

#include <filesystem>

#include <opencv2/core.hpp>

namespace lslam {

// Throws std::runtime_error naming `path` when encoding or writing fails.
void WritePngAtomically(const std::filesystem::path& path, const cv::Mat& bgr);

}  // namespace lslam
