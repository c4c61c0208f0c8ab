#include "latentslam/source/capture_source.h"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "latentslam/io/flight.h"
#include "latentslam/source/frame_buffer.h"
#include "latentslam/source/frame_rate.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/text.h"

namespace lslam {
namespace fs = std::filesystem;
namespace {

std::string RectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

// ---------------------------------------------------------------------------------------------
// Videos and cameras: OpenCV VideoCapture, the first frame read on open to check it works.

class CaptureSource : public FrameSource {
 public:
  bool Next(Frame& f) override {
    if (done_) return false;
    if (!pending_) {
      bool ok = false;
      try {
        ok = cap_.read(bgr_);
      } catch (const cv::Exception&) {
        ok = false;
      }
      if (!ok || bgr_.empty()) {
        done_ = true;
        cap_.release();
        return false;
      }
    }
    pending_ = false;
    if (bgr_.cols != width_ || bgr_.rows != height_) {
      throw DataError(name_ + ": frame " + std::to_string(count_) + ": size " + SizeText(bgr_.cols, bgr_.rows) +
                      ", the first frame was " + SizeText(width_, height_));
    }
    ToRgb(crop_ ? bgr_(*crop_) : bgr_, f.rgb);
    f.index = count_++;
    f.timestamp = Timestamp(f.index);
    ClearExtras(f);
    return true;
  }
  double frame_rate_hz() const override { return rate_; }
  // What the container declares (a camera declares nothing, some videos a wrong count).
  int64_t frame_count() const override {
    const double n = cap_.get(cv::CAP_PROP_FRAME_COUNT);
    return n > 0 && n < 1e12 ? static_cast<int64_t>(n) : 0;
  }
  std::string label() const override {
    std::string s = name_ + ": " + SizeText(width_, height_);
    if (crop_) s += ", crop " + RectText(*crop_) + " -> " + SizeText(crop_->width, crop_->height);
    return s + ", " + NumberText(rate_) + " fps";
  }

 protected:
  // `name` starts every message: the file, or "camera N".
  explicit CaptureSource(std::string name) : name_(std::move(name)) {}

  // Reads the first frame (kept for the first Next()) and checks the crop against it.
  void Start(std::optional<cv::Rect> crop, double fallback_hz) {
    // The size the container declares is checked before a frame is decoded, the frame's after.
    CheckSize(cap_.get(cv::CAP_PROP_FRAME_WIDTH), cap_.get(cv::CAP_PROP_FRAME_HEIGHT));
    bool ok = false;
    try {
      ok = cap_.isOpened() && cap_.read(bgr_) && !bgr_.empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw DataError(name_ + ": no frame could be read");
    CheckSize(bgr_.cols, bgr_.rows);
    if (bgr_.depth() != CV_8U || (bgr_.channels() != 1 && bgr_.channels() != 3 && bgr_.channels() != 4)) {
      throw DataError(name_ + ": unsupported pixel format (OpenCV type " + std::to_string(bgr_.type()) + ")");
    }
    width_ = bgr_.cols;
    height_ = bgr_.rows;
    if (crop) {
      const cv::Rect full(0, 0, width_, height_);
      if (crop->width <= 0 || crop->height <= 0 || (full & *crop) != *crop) {
        throw ConfigError(name_ + ": --crop " + RectText(*crop) + ": outside the " + SizeText(width_, height_) +
                          " frame");
      }
    }
    crop_ = crop;
    const double hz = cap_.get(cv::CAP_PROP_FPS);
    rate_ = std::isfinite(hz) && hz > 0 && hz < 1000 ? hz : fallback_hz;
    pending_ = true;
  }
  virtual double Timestamp(int64_t index) const = 0;

  void CheckSize(double width, double height) const {
    if (width > double(kMaxFrameSide) || height > double(kMaxFrameSide)) {
      throw DataError(name_ + ": frames of " + NumberText(width) + "x" + NumberText(height) +
                      " pixels, more than the " + std::to_string(kMaxFrameSide) +
                      " pixels a side that frames may have");
    }
  }

  std::string name_;
  cv::VideoCapture cap_;
  double rate_ = 10;

 private:
  std::optional<cv::Rect> crop_;
  cv::Mat bgr_;
  int width_ = 0;
  int height_ = 0;
  bool pending_ = false;  // bgr_ holds a frame not handed out yet
  bool done_ = false;
  int64_t count_ = 0;
};

class VideoSource final : public CaptureSource {
 public:
  VideoSource(const std::string& path, std::optional<cv::Rect> crop, double fps_if_unknown) : CaptureSource(path) {
    CheckRate(fps_if_unknown, "video source: fps_if_unknown");
    std::error_code ec;
    if (!fs::exists(path, ec)) throw DataError(path + ": video: no such file");
    if (fs::is_directory(path, ec)) {
      throw DataError(path + ": video: is a folder (a folder of images is an image source)");
    }
    bool opened = false;
    // FFmpeg's own log ("moov atom not found", ...) would print beside our one error line: OpenCV
    // reads this variable when its FFmpeg backend starts, and -8 is AV_LOG_QUIET. A user's own
    // setting wins.
    ::setenv("OPENCV_FFMPEG_LOGLEVEL", "-8", /*overwrite=*/0);
    try {
      // FFmpeg alone when there: the other backends flood stderr when they fail.
      const bool ffmpeg = cv::videoio_registry::hasBackend(cv::CAP_FFMPEG);
      opened = cap_.open(path, ffmpeg ? cv::CAP_FFMPEG : cv::CAP_ANY);
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (!opened) throw DataError(path + ": video: cannot be opened (not a video OpenCV decodes)");
    Start(crop, fps_if_unknown);
  }
  std::string label() const override { return "video " + CaptureSource::label(); }

 private:
  double Timestamp(int64_t index) const override { return static_cast<double>(index) / rate_; }
};

class CameraSource final : public CaptureSource {
 public:
  CameraSource(int device, std::optional<cv::Rect> crop) : CaptureSource("camera " + std::to_string(device)) {
    bool opened = false;
    try {
      // V4L2 alone when there, as FFmpeg for files.
      const bool v4l2 = cv::videoio_registry::hasBackend(cv::CAP_V4L2);
      opened = device >= 0 && cap_.open(device, v4l2 ? cv::CAP_V4L2 : cv::CAP_ANY);
    } catch (const cv::Exception&) {
      opened = false;
    }
    if (!opened) throw DataError(name_ + ": cannot be opened (OpenCV VideoCapture device)");
    start_ = std::chrono::steady_clock::now();
    Start(crop, 30.0);
  }

 private:
  double Timestamp(int64_t) const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }
  std::chrono::steady_clock::time_point start_;
};

}  // namespace

std::unique_ptr<FrameSource> OpenVideoSource(const std::string& video, std::optional<cv::Rect> crop,
                                             double fps_if_unknown) {
  return std::make_unique<VideoSource>(video, crop, fps_if_unknown);
}

std::unique_ptr<FrameSource> OpenCameraSource(int device, std::optional<cv::Rect> crop) {
  return std::make_unique<CameraSource>(device, crop);
}

cv::Rect ParseCrop(const std::string& text) {
  const std::vector<std::string> parts = SplitCsvFields(text);
  long v[4] = {0, 0, 0, 0};
  bool ok = parts.size() == 4;
  for (size_t i = 0; ok && i < 4; ++i) {
    const std::string& p = parts[i];
    char* end = nullptr;
    errno = 0;
    v[i] = std::strtol(p.c_str(), &end, 10);
    ok = !p.empty() && end == p.c_str() + p.size() && errno == 0 && v[i] >= 0 && v[i] <= (1L << 20) &&
         (i < 2 || v[i] > 0);
  }
  if (!ok) {
    throw ConfigError("--crop " + text + ": expected x,y,w,h in whole pixels (x, y >= 0; w, h > 0)");
  }
  return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]), static_cast<int>(v[3])};
}

}  // namespace lslam
