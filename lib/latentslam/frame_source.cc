#include "latentslam/frame_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/videoio/registry.hpp>

#include "latentslam/errors.h"
#include "latentslam/flight.h"

namespace lslam {
namespace fs = std::filesystem;

namespace {

std::string SizeText(int width, int height) {
  return std::to_string(width) + "x" + std::to_string(height);
}

std::string RectText(const cv::Rect& r) {
  return std::to_string(r.x) + "," + std::to_string(r.y) + "," + std::to_string(r.width) + "," +
         std::to_string(r.height);
}

std::string NumberText(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

// 1 / the median interval between timestamps, or `fallback` when there is none.
double MedianRate(const std::vector<double>& t, double fallback) {
  if (t.size() < 2) return fallback;
  std::vector<double> dt(t.size() - 1);
  for (size_t i = 0; i + 1 < t.size(); ++i) dt[i] = t[i + 1] - t[i];
  const auto mid = dt.begin() + static_cast<std::ptrdiff_t>(dt.size() / 2);
  std::nth_element(dt.begin(), mid, dt.end());
  return std::isfinite(*mid) && *mid > 0 ? 1.0 / *mid : fallback;
}

void CheckRate(double hz, const char* what) {
  if (!std::isfinite(hz) || hz <= 0) {
    throw std::invalid_argument(std::string(what) + " must be positive, got " + NumberText(hz));
  }
}

// Makes `m` a continuous rows x cols CV_8UC3 matrix, keeping its buffer when it already is one.
void Prepare(cv::Mat& m, int rows, int cols) {
  if (!m.isContinuous()) m.release();
  m.create(rows, cols, CV_8UC3);
}

// A decoded OpenCV image (BGR, or gray / BGRA) into `rgb`, reusing rgb's buffer.
void ToRgb(const cv::Mat& src, cv::Mat& rgb) {
  Prepare(rgb, src.rows, src.cols);
  switch (src.channels()) {
    case 1: cv::cvtColor(src, rgb, cv::COLOR_GRAY2RGB); break;
    case 4: cv::cvtColor(src, rgb, cv::COLOR_BGRA2RGB); break;
    default: cv::cvtColor(src, rgb, cv::COLOR_BGR2RGB); break;
  }
}

void ClearExtras(Frame& f) {
  f.odometry.reset();
  f.velocity.reset();
  f.action.clear();
  f.groundtruth.reset();
}

// ---------------------------------------------------------------------------------------------

class FlightSource final : public FrameSource {
 public:
  explicit FlightSource(const std::string& path)
      : reader_(path), rate_(MedianRate(reader_.tracks().timestamps, 10.0)) {}

  bool Next(Frame& f) override {
    if (next_ >= reader_.size()) return false;
    const FlightTracks& t = reader_.tracks();
    const size_t i = next_++;
    Prepare(f.rgb, reader_.height(), reader_.width());
    reader_.ReadFrames(i, 1, f.rgb.data);
    f.index = static_cast<int64_t>(i);
    f.timestamp = t.timestamps[i];
    f.odometry = t.odometry.row(static_cast<Eigen::Index>(i)).transpose();
    const float* a = t.actions.data() + i * static_cast<size_t>(t.actions.cols());
    f.action.assign(a, a + t.actions.cols());
    if (t.has_groundtruth()) {
      const Eigen::Index g = t.groundtruth.cols();
      if (!f.groundtruth || f.groundtruth->size() != g) f.groundtruth.emplace(g);
      *f.groundtruth = t.groundtruth.row(static_cast<Eigen::Index>(i)).transpose();
    } else {
      f.groundtruth.reset();
    }
    return true;
  }
  double frame_rate_hz() const override { return rate_; }
  std::vector<std::string> action_names() const override { return reader_.tracks().action_names; }
  std::string describe() const override { return "flight " + Summarize(reader_); }

 private:
  FlightReader reader_;
  double rate_;
  size_t next_ = 0;
};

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
      throw DataError(name_ + ": frame " + std::to_string(count_) + ": size " +
                      SizeText(bgr_.cols, bgr_.rows) + ", the first frame was " +
                      SizeText(width_, height_));
    }
    ToRgb(crop_ ? bgr_(*crop_) : bgr_, f.rgb);
    f.index = count_++;
    f.timestamp = Timestamp(f.index);
    ClearExtras(f);
    return true;
  }
  double frame_rate_hz() const override { return rate_; }
  std::string describe() const override {
    std::string s = name_ + ": " + SizeText(width_, height_);
    if (crop_) s += ", crop " + RectText(*crop_) + " -> " + SizeText(crop_->width, crop_->height);
    return s + ", " + NumberText(rate_) + " fps";
  }

 protected:
  // `name` starts every message: the file, or "camera N".
  explicit CaptureSource(std::string name) : name_(std::move(name)) {}

  // Reads the first frame (kept for the first Next()) and checks the crop against it.
  void Start(std::optional<cv::Rect> crop, double fallback_hz) {
    bool ok = false;
    try {
      ok = cap_.isOpened() && cap_.read(bgr_) && !bgr_.empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw DataError(name_ + ": no frame could be read");
    if (bgr_.depth() != CV_8U || (bgr_.channels() != 1 && bgr_.channels() != 3 &&
                                  bgr_.channels() != 4)) {
      throw DataError(name_ + ": unsupported pixel format (OpenCV type " +
                      std::to_string(bgr_.type()) + ")");
    }
    width_ = bgr_.cols;
    height_ = bgr_.rows;
    if (crop) {
      const cv::Rect full(0, 0, width_, height_);
      if (crop->width <= 0 || crop->height <= 0 || (full & *crop) != *crop) {
        throw ConfigError(name_ + ": --crop " + RectText(*crop) + ": outside the " +
                          SizeText(width_, height_) + " frame");
      }
    }
    crop_ = crop;
    const double hz = cap_.get(cv::CAP_PROP_FPS);
    rate_ = std::isfinite(hz) && hz > 0 && hz < 1000 ? hz : fallback_hz;
    pending_ = true;
  }
  virtual double Timestamp(int64_t index) const = 0;

  std::string name_;
  cv::VideoCapture cap_;
  double rate_ = 10;

 private:
  std::optional<cv::Rect> crop_;
  cv::Mat bgr_;
  int width_ = 0;
  int height_ = 0;
  bool pending_ = false;   // bgr_ holds a frame not handed out yet
  bool done_ = false;
  int64_t count_ = 0;
};

class VideoSource final : public CaptureSource {
 public:
  VideoSource(const std::string& path, std::optional<cv::Rect> crop, double fps_if_unknown)
      : CaptureSource(path) {
    CheckRate(fps_if_unknown, "video source: fps_if_unknown");
    std::error_code ec;
    if (!fs::exists(path, ec)) throw DataError(path + ": video: no such file");
    if (fs::is_directory(path, ec)) {
      throw DataError(path + ": video: is a folder (a folder of images is an image source)");
    }
    bool opened = false;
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
  std::string describe() const override { return "video " + CaptureSource::describe(); }

 private:
  double Timestamp(int64_t index) const override { return static_cast<double>(index) / rate_; }
};

class CameraSource final : public CaptureSource {
 public:
  CameraSource(int device, std::optional<cv::Rect> crop)
      : CaptureSource("camera " + std::to_string(device)) {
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

// ---------------------------------------------------------------------------------------------
// Image folders

bool IsDigit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

// Natural order: digit runs compare by value, so "frame2" < "frame10".
bool NaturalLess(const std::string& a, const std::string& b) {
  size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (IsDigit(a[i]) && IsDigit(b[j])) {
      while (i + 1 < a.size() && a[i] == '0' && IsDigit(a[i + 1])) ++i;
      while (j + 1 < b.size() && b[j] == '0' && IsDigit(b[j + 1])) ++j;
      size_t ie = i, je = j;
      while (ie < a.size() && IsDigit(a[ie])) ++ie;
      while (je < b.size() && IsDigit(b[je])) ++je;
      if (ie - i != je - j) return ie - i < je - j;
      const int c = a.compare(i, ie - i, b, j, je - j);
      if (c != 0) return c < 0;
      i = ie;
      j = je;
    } else {
      if (a[i] != b[j]) return a[i] < b[j];
      ++i;
      ++j;
    }
  }
  if (i < a.size() || j < b.size()) return i == a.size();
  return a < b;   // equal up to leading zeros
}

bool IsImage(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png" || ext == ".jpg" || ext == ".jpeg";
}

std::vector<fs::path> ListImages(const std::string& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw DataError(dir + ": images: no such folder");
  if (!fs::is_directory(dir, ec)) throw DataError(dir + ": images: not a folder");
  std::vector<fs::path> files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    if (it->is_regular_file(ec) && IsImage(it->path())) files.push_back(it->path());
  }
  if (ec) throw DataError(dir + ": images: cannot be listed: " + ec.message());
  if (files.empty()) throw DataError(dir + ": images: no .png, .jpg or .jpeg files");
  std::sort(files.begin(), files.end(), [](const fs::path& a, const fs::path& b) {
    return NaturalLess(a.filename().string(), b.filename().string());
  });
  return files;
}

// Reads a whole file into `bytes` (reusing its capacity; plain POSIX I/O, no stream buffers).
void ReadBytes(const fs::path& file, std::vector<uchar>& bytes) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw DataError(file.string() + ": cannot be opened: " + std::strerror(errno));
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0;
  if (ok) {
    bytes.resize(static_cast<size_t>(st.st_size));
    size_t done = 0;
    while (ok && done < bytes.size()) {
      const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
      if (n <= 0) ok = false;
      else done += static_cast<size_t>(n);
    }
  }
  ::close(fd);
  if (!ok) throw DataError(file.string() + ": cannot be read");
}

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  std::string t = s.substr(b, e - b);
  if (t.size() >= 2 && t.front() == '"' && t.back() == '"') t = t.substr(1, t.size() - 2);
  return t;
}

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  size_t start = 0;
  while (true) {
    const size_t comma = line.find(',', start);
    out.push_back(Trim(line.substr(start, comma - start)));
    if (comma == std::string::npos) return out;
    start = comma + 1;
  }
}

struct CsvOdometry {
  bool velocity = false;            // rows are vx, vy, 0, vyaw (body frame) rather than poses
  std::vector<Eigen::Vector4f> poses;
  std::vector<double> timestamps;   // empty without a timestamp column
};

CsvOdometry ReadOdometryCsv(const std::string& csv, size_t images, const std::string& dir) {
  std::ifstream in(csv);
  if (!in) throw DataError(csv + ": odometry: cannot be opened");
  std::string line;
  int number = 0;
  auto fail = [&](const std::string& where, const std::string& problem) -> void {
    throw DataError(csv + ": line " + std::to_string(number) + where + ": " + problem);
  };
  auto blank = [](const std::string& s) {
    return std::all_of(s.begin(), s.end(),
                       [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
  };

  // Header: column name -> index.
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++number;
    if (number == 1 && line.rfind("\xEF\xBB\xBF", 0) == 0) line.erase(0, 3);   // UTF-8 BOM
    if (!blank(line)) {
      header = SplitCsv(line);
      break;
    }
  }
  if (header.empty()) {
    number = std::max(number, 1);
    fail("", "no header row (expected columns x, y, yaw, or vx, vy, vyaw, and optionally z, timestamp, frame)");
  }
  for (std::string& h : header) {
    for (char& c : h) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  auto find = [&](const std::string& name) -> int {
    int found = -1;
    for (size_t i = 0; i < header.size(); ++i) {
      if (header[i] != name) continue;
      if (found >= 0) fail(", column " + name, "named twice in the header");
      found = static_cast<int>(i);
    }
    return found;
  };
  std::string names;
  for (const std::string& h : header) names += (names.empty() ? "" : ", ") + h;
  auto require = [&](const std::string& name) {
    const int i = find(name);
    if (i < 0) fail(", column " + name, "missing from the header (it names: " + names + ")");
    return i;
  };
  CsvOdometry out;
  // Absolute poses (x, y, yaw), or body-frame velocities (vx forward, vy left in m/s, vyaw in
  // rad/s) when there is no x column but a vx one.
  out.velocity = find("x") < 0 && find("vx") >= 0;
  const int cx = require(out.velocity ? "vx" : "x"), cy = require(out.velocity ? "vy" : "y"),
            cyaw = require(out.velocity ? "vyaw" : "yaw");
  const int cz = out.velocity ? -1 : find("z"), cframe = find("frame");
  int ct = find("timestamp");
  const int ctime = find("time");
  if (ct >= 0 && ctime >= 0) fail(", column time", "both timestamp and time are given");
  if (ct < 0) ct = ctime;

  out.poses.reserve(images);
  double first_frame = 0;
  int last_line = number;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (blank(line)) continue;
    last_line = number;
    if (out.poses.size() == images) {
      fail("", "more rows than the " + std::to_string(images) + " images in " + dir);
    }
    const std::vector<std::string> fields = SplitCsv(line);
    auto value = [&](int col) {
      const std::string& name = header[static_cast<size_t>(col)];
      if (static_cast<size_t>(col) >= fields.size()) {
        fail(", column " + name, "missing (the row has " + std::to_string(fields.size()) +
                                     " fields, the header " + std::to_string(header.size()) + ")");
      }
      const std::string& text = fields[static_cast<size_t>(col)];
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(v)) {
        fail(", column " + name, "'" + text + "' is not a finite number");
      }
      return v;
    };
    out.poses.emplace_back(static_cast<float>(value(cx)), static_cast<float>(value(cy)),
                           cz >= 0 ? static_cast<float>(value(cz)) : 0.0f,
                           static_cast<float>(value(cyaw)));
    if (cframe >= 0) {
      const double fr = value(cframe);
      if (out.poses.size() == 1) first_frame = fr;
      const double expected = first_frame + static_cast<double>(out.poses.size() - 1);
      if (fr != expected) {
        fail(", column " + header[static_cast<size_t>(cframe)],
             NumberText(fr) + ", expected " + NumberText(expected) +
                 " (frames count up by one, one row per image)");
      }
    }
    if (ct >= 0) {
      const double t = value(ct);
      if (!out.timestamps.empty() && !(t > out.timestamps.back())) {
        fail(", column " + header[static_cast<size_t>(ct)],
             NumberText(t) + " is not after the previous row's " +
                 NumberText(out.timestamps.back()));
      }
      out.timestamps.push_back(t);
    }
  }
  if (out.poses.size() != images) {
    number = last_line;
    const size_t rows = out.poses.size();
    fail("", "the file ends after " + std::to_string(rows) + (rows == 1 ? " row" : " rows") +
                 ", but " + dir + " has " + std::to_string(images) + " images");
  }
  return out;
}

class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(const std::string& dir, const std::string& csv, double fps)
      : dir_(dir), csv_(csv), files_(ListImages(dir)) {
    CheckRate(fps, "image folder source: fps");
    if (!csv.empty()) odometry_ = ReadOdometryCsv(csv, files_.size(), dir);
    rate_ = MedianRate(odometry_.timestamps, fps);
    Decode(0);   // learns the size and checks the first image decodes
    width_ = bgr_.cols;
    height_ = bgr_.rows;
    pending_ = true;
  }

  bool Next(Frame& f) override {
    if (next_ >= files_.size()) return false;
    const size_t i = next_++;
    if (!pending_) Decode(i);
    pending_ = false;
    if (bgr_.cols != width_ || bgr_.rows != height_) {
      throw DataError(files_[i].string() + ": image: size " + SizeText(bgr_.cols, bgr_.rows) +
                      ", but " + files_[0].filename().string() + " is " +
                      SizeText(width_, height_) + " (a folder's images must share one size)");
    }
    ToRgb(bgr_, f.rgb);
    f.index = static_cast<int64_t>(i);
    f.timestamp = odometry_.timestamps.empty() ? static_cast<double>(i) / rate_
                                               : odometry_.timestamps[i];
    ClearExtras(f);
    f.velocity.reset();
    if (!odometry_.poses.empty() && odometry_.velocity) {
      f.velocity = Eigen::Vector3f(odometry_.poses[i][0], odometry_.poses[i][1], odometry_.poses[i][3]);
    } else if (!odometry_.poses.empty()) {
      f.odometry = odometry_.poses[i];
    }
    return true;
  }
  double frame_rate_hz() const override { return rate_; }
  std::string describe() const override {
    return "images " + dir_ + ": " + std::to_string(files_.size()) + " frames " +
           SizeText(width_, height_) + ", " + (csv_.empty() ? "no odometry" : "odometry " + csv_) +
           ", " + NumberText(rate_) + " fps";
  }

 private:
  void Decode(size_t i) {
    ReadBytes(files_[i], bytes_);
    bool ok = false;
    try {
      ok = !bytes_.empty() && !cv::imdecode(bytes_, cv::IMREAD_COLOR, &bgr_).empty();
    } catch (const cv::Exception&) {
      ok = false;
    }
    if (!ok) throw DataError(files_[i].string() + ": image: cannot be decoded");
  }

  std::string dir_, csv_;
  std::vector<fs::path> files_;
  CsvOdometry odometry_;
  double rate_ = 10;
  std::vector<uchar> bytes_;
  cv::Mat bgr_;
  int width_ = 0, height_ = 0;
  size_t next_ = 0;
  bool pending_ = false;
};

}  // namespace

std::unique_ptr<FrameSource> OpenFlightSource(const std::string& h5) {
  return std::make_unique<FlightSource>(h5);
}

std::unique_ptr<FrameSource> OpenVideoSource(const std::string& video,
                                             std::optional<cv::Rect> crop,
                                             double fps_if_unknown) {
  return std::make_unique<VideoSource>(video, crop, fps_if_unknown);
}

std::unique_ptr<FrameSource> OpenImageFolderSource(const std::string& dir,
                                                   const std::string& odometry_csv, double fps) {
  return std::make_unique<ImageFolderSource>(dir, odometry_csv, fps);
}

std::unique_ptr<FrameSource> OpenCameraSource(int device, std::optional<cv::Rect> crop) {
  return std::make_unique<CameraSource>(device, crop);
}

cv::Rect ParseCrop(const std::string& text) {
  const std::vector<std::string> parts = SplitCsv(text);
  long v[4] = {0, 0, 0, 0};
  bool ok = parts.size() == 4;
  for (size_t i = 0; ok && i < 4; ++i) {
    const std::string& p = parts[i];
    char* end = nullptr;
    errno = 0;
    v[i] = std::strtol(p.c_str(), &end, 10);
    ok = !p.empty() && end == p.c_str() + p.size() && errno == 0 && v[i] >= 0 &&
         v[i] <= (1L << 20) && (i < 2 || v[i] > 0);
  }
  if (!ok) {
    throw ConfigError("--crop " + text +
                      ": expected x,y,w,h in whole pixels (x, y >= 0; w, h > 0)");
  }
  return {static_cast<int>(v[0]), static_cast<int>(v[1]), static_cast<int>(v[2]),
          static_cast<int>(v[3])};
}

}  // namespace lslam
