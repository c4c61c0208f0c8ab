#include "latentslam/io/image_folder_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <opencv2/imgcodecs.hpp>

#include "latentslam/io/odometry_csv.h"
#include "latentslam/io/source_support.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace fs = std::filesystem;
namespace {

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


class ImageFolderSource final : public FrameSource {
 public:
  ImageFolderSource(const std::string& dir, const std::string& csv, double fps)
      : dir_(dir), csv_(csv), files_(ListImages(dir)) {
    CheckRate(fps, "image folder source: fps");
    if (!csv.empty()) odometry_ = ReadOdometryCsv(csv, files_.size(), dir);
    Start(fps);
  }
  // Listed images with their times (a dataset's index file), for `label`.
  ImageFolderSource(const std::string& label, std::vector<fs::path> files, std::vector<double> timestamps)
      : dir_(label), csv_(""), files_(std::move(files)) {
    if (files_.empty()) throw DataError(label + ": no images listed");
    odometry_.timestamps = std::move(timestamps);
    Start(10);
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
  int64_t frame_count() const override { return static_cast<int64_t>(files_.size()); }
  std::string label() const override {
    return "images " + dir_ + ": " + std::to_string(files_.size()) + " frames " +
           SizeText(width_, height_) + ", " + (csv_.empty() ? "no odometry" : "odometry " + csv_) +
           ", " + NumberText(rate_) + " fps";
  }

 private:
  void Start(double fps) {
    rate_ = MedianRate(odometry_.timestamps, fps);
    Decode(0);   // learns the size and checks the first image decodes
    width_ = bgr_.cols;
    height_ = bgr_.rows;
    pending_ = true;
  }

  void Decode(size_t i) {
    ReadBytes(files_[i], bytes_);
    bool ok = false;
    // imdecode leaves its output as it was when it fails: without the release a broken image
    // would silently repeat the previous frame.
    bgr_.release();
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

std::unique_ptr<FrameSource> OpenImageFolderSource(const std::string& dir,
                                                   const std::string& odometry_csv, double fps) {
  return std::make_unique<ImageFolderSource>(dir, odometry_csv, fps);
}

std::unique_ptr<FrameSource> OpenImageListSource(const std::string& label, std::vector<std::filesystem::path> files,
                                                 std::vector<double> timestamps) {
  return std::make_unique<ImageFolderSource>(label, std::move(files), std::move(timestamps));
}

}  // namespace lslam
