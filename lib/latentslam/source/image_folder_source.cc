#include "latentslam/source/image_folder_source.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <system_error>

#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>
#include <png.h>

#include "latentslam/io/flight.h"
#include "latentslam/source/frame_buffer.h"
#include "latentslam/source/frame_rate.h"
#include "latentslam/source/odometry_csv.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/text.h"
#include "latentslam/util/utf8.h"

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
  return a < b;  // equal up to leading zeros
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

// The largest image file read: a frame of kMaxFrameSide a side, 16-bit RGBA and stored without
// compression, takes 134 MB.
constexpr long long kMaxImageFileBytes = 256LL << 20;

// Reads a whole file into `bytes` (reusing its capacity; plain POSIX I/O, no stream buffers).
void ReadBytes(const fs::path& file, std::vector<uchar>& bytes) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw DataError(file.string() + ": cannot be opened: " + std::strerror(errno));
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0;
  if (ok && st.st_size > kMaxImageFileBytes) {
    ::close(fd);
    throw DataError(file.string() + ": image: " + std::to_string(st.st_size) + " bytes, more than the " +
                    std::to_string(kMaxImageFileBytes) + " an image of frames' size may take");
  }
  if (ok) {
    bytes.resize(static_cast<size_t>(st.st_size));
    size_t done = 0;
    while (ok && done < bytes.size()) {
      const ssize_t n = ::read(fd, bytes.data() + done, bytes.size() - done);
      if (n <= 0)
        ok = false;
      else
        done += static_cast<size_t>(n);
    }
  }
  ::close(fd);
  if (!ok) throw DataError(file.string() + ": cannot be read");
}

// ---------------------------------------------------------------------------------------------
// Decoding, checked: libpng and libjpeg directly rather than through OpenCV, which prints their
// messages on stderr and returns what a damaged file still gives. Here any error or warning of
// theirs refuses the file (a PNG's CRCs, of every chunk up to IEND; a JPEG's premature end or
// corrupt data), their messages go into the one error line, and the size in the header is
// checked before any pixel is allocated. Both library's error handlers leave by longjmp, so the
// functions that set the jump points hold no objects with destructors.

// What a decoder reports: the problem, "" when the image decoded.
struct DecodeState {
  const uchar* data = nullptr;
  size_t size = 0, pos = 0;
  char problem[JMSG_LENGTH_MAX + 64] = {};
};

bool SizeOk(DecodeState& d, unsigned long width, unsigned long height) {
  if (width <= kMaxFrameSide && height <= kMaxFrameSide) return true;
  std::snprintf(d.problem, sizeof d.problem,
                "%lux%lu pixels, more than the %llu pixels a side "
                "that frames may have",
                width, height, kMaxFrameSide);
  return false;
}

void PngError(png_structp png, png_const_charp message) {
  auto* d = static_cast<DecodeState*>(png_get_error_ptr(png));
  std::snprintf(d->problem, sizeof d->problem, "corrupt PNG: %s", message);
  png_longjmp(png, 1);
}
// Warnings are about ancillary chunks that are well-formed (an sRGB profile's oddities): not
// damage, and not for stderr.
void PngWarning(png_structp, png_const_charp) {}

void PngRead(png_structp png, png_bytep out, size_t n) {
  auto* d = static_cast<DecodeState*>(png_get_io_ptr(png));
  if (d->size - d->pos < n) png_error(png, "truncated (the file ends before its IEND chunk)");
  std::memcpy(out, d->data + d->pos, n);
  d->pos += n;
}

bool ReadPng(png_structp png, png_infop info, DecodeState* d, cv::Mat* bgr) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_set_crc_action(png, PNG_CRC_DEFAULT, PNG_CRC_ERROR_QUIT);  // ancillary chunks' CRCs too
  png_set_read_fn(png, d, PngRead);
  png_read_info(png, info);
  if (!SizeOk(*d, png_get_image_width(png, info), png_get_image_height(png, info))) return false;
  // As OpenCV's IMREAD_COLOR: 8-bit BGR, alpha dropped.
  const int type = png_get_color_type(png, info);
  png_set_strip_16(png);
  png_set_strip_alpha(png);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if ((type & PNG_COLOR_MASK_COLOR) == 0) {
    png_set_expand_gray_1_2_4_to_8(png);
    png_set_gray_to_rgb(png);
  }
  png_set_bgr(png);
  const int passes = png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int width = static_cast<int>(png_get_image_width(png, info));
  const int height = static_cast<int>(png_get_image_height(png, info));
  if (png_get_rowbytes(png, info) != static_cast<size_t>(width) * 3) {
    png_error(png, "an unsupported pixel layout");
  }
  bgr->create(height, width, CV_8UC3);
  for (int p = 0; p < passes; ++p) {
    for (int y = 0; y < height; ++y) png_read_row(png, bgr->ptr(y), nullptr);
  }
  png_read_end(png, nullptr);  // the chunks after the pixels, up to IEND
  return true;
}

struct JpegErrors {
  jpeg_error_mgr mgr;
  std::jmp_buf jump;
  DecodeState* state;
};

void JpegFail(j_common_ptr c) {
  auto* e = reinterpret_cast<JpegErrors*>(c->err);
  char message[JMSG_LENGTH_MAX] = {};
  (*c->err->format_message)(c, message);
  std::snprintf(e->state->problem, sizeof e->state->problem, "corrupt JPEG: %s", message);
  std::longjmp(e->jump, 1);
}
// Level -1 is a warning: a premature end, corrupt data (libjpeg decodes on and prints it);
// here it refuses the file. Other levels are trace messages.
void JpegMessage(j_common_ptr c, int level) {
  if (level < 0) JpegFail(c);
}
void JpegQuiet(j_common_ptr) {}

bool ReadJpeg(jpeg_decompress_struct* j, JpegErrors* e, cv::Mat* bgr) {
  if (setjmp(e->jump)) return false;
  jpeg_create_decompress(j);
  jpeg_mem_src(j, e->state->data, static_cast<unsigned long>(e->state->size));
  jpeg_read_header(j, TRUE);
  if (!SizeOk(*e->state, j->image_width, j->image_height)) return false;
  j->out_color_space = JCS_EXT_BGR;
  jpeg_start_decompress(j);
  bgr->create(static_cast<int>(j->output_height), static_cast<int>(j->output_width), CV_8UC3);
  while (j->output_scanline < j->output_height) {
    JSAMPROW row = bgr->ptr(static_cast<int>(j->output_scanline));
    jpeg_read_scanlines(j, &row, 1);
  }
  jpeg_finish_decompress(j);  // up to the end-of-image marker
  return true;
}

// `bytes` (the file `file`) as BGR into `bgr`; DataError naming the file and the problem.
void DecodeImage(const fs::path& file, const std::vector<uchar>& bytes, cv::Mat& bgr) {
  DecodeState d;
  d.data = bytes.data();
  d.size = bytes.size();
  bool ok = false;
  if (bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0) {
    png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, &d, PngError, PngWarning);
    png_infop info = png != nullptr ? png_create_info_struct(png) : nullptr;
    ok = info != nullptr && ReadPng(png, info, &d, &bgr);
    if (info == nullptr) std::snprintf(d.problem, sizeof d.problem, "out of memory");
    png_destroy_read_struct(&png, &info, nullptr);
  } else if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) {
    jpeg_decompress_struct j{};
    JpegErrors e{};
    e.state = &d;
    j.err = jpeg_std_error(&e.mgr);
    e.mgr.error_exit = JpegFail;
    e.mgr.emit_message = JpegMessage;
    e.mgr.output_message = JpegQuiet;
    ok = ReadJpeg(&j, &e, &bgr);
    jpeg_destroy_decompress(&j);
  } else {
    std::snprintf(d.problem, sizeof d.problem, "%s", bytes.empty() ? "an empty file" : "not a PNG or JPEG file");
  }
  if (!ok) {
    // imdecode-like: a failed decode leaves no image, never the previous frame's.
    bgr.release();
    throw DataError(file.string() + ": image: cannot be decoded: " + Printable(d.problem, 200));
  }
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
      throw DataError(files_[i].string() + ": image: size " + SizeText(bgr_.cols, bgr_.rows) + ", but " +
                      files_[0].filename().string() + " is " + SizeText(width_, height_) +
                      " (a folder's images must share one size)");
    }
    ToRgb(bgr_, f.rgb);
    f.index = static_cast<int64_t>(i);
    f.timestamp = odometry_.timestamps.empty() ? static_cast<double>(i) / rate_ : odometry_.timestamps[i];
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
    return "images " + dir_ + ": " + std::to_string(files_.size()) + " frames " + SizeText(width_, height_) + ", " +
           (csv_.empty() ? "no odometry" : "odometry " + csv_) + ", " + NumberText(rate_) + " fps";
  }

 private:
  void Start(double fps) {
    rate_ = MedianRate(odometry_.timestamps, fps);
    Decode(0);  // learns the size and checks the first image decodes
    width_ = bgr_.cols;
    height_ = bgr_.rows;
    pending_ = true;
  }

  void Decode(size_t i) {
    ReadBytes(files_[i], bytes_);
    DecodeImage(files_[i], bytes_, bgr_);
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

std::unique_ptr<FrameSource> OpenImageFolderSource(const std::string& dir, const std::string& odometry_csv,
                                                   double fps) {
  return std::make_unique<ImageFolderSource>(dir, odometry_csv, fps);
}

std::unique_ptr<FrameSource> OpenImageListSource(const std::string& label, std::vector<std::filesystem::path> files,
                                                 std::vector<double> timestamps) {
  return std::make_unique<ImageFolderSource>(label, std::move(files), std::move(timestamps));
}

}  // namespace lslam
