#include "latentslam/util/png_file.h"

#include <opencv2/imgcodecs.hpp>

#include <stdexcept>
#include <string_view>
#include <vector>

#include "latentslam/util/atomic_file.h"

namespace lslam {

void WritePngAtomically(const std::filesystem::path& path, const cv::Mat& bgr) {
  std::vector<uint8_t> bytes;
  if (!cv::imencode(".png", bgr, bytes)) throw std::runtime_error(path.string() + ": PNG encoding failed");
  WriteFileAtomically(path, std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

}  // namespace lslam
