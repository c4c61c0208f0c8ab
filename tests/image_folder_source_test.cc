#include "latentslam/source/image_folder_source.h"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "flight_fixtures.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {
namespace fs = std::filesystem;
using testing::ErrorOf;
using testing::ExpectOneLineWith;

const std::string kReal = testing::RealDataDir();

TEST(ImageFolderSourceTest, CorridorFolderGives111Frames) {
  const std::string dir = kReal + "/corridor/ref";
  LSLAM_SKIP_UNLESS_EXISTS(dir);
  auto source = OpenImageFolderSource(dir, "");
  EXPECT_NEAR(source->frame_rate_hz(), 10.0, 1e-9);
  Frame frame;
  int n = 0;
  while (source->Next(frame)) {
    EXPECT_EQ(frame.index, n);
    EXPECT_NEAR(frame.timestamp, n / 10.0, 1e-9);
    ASSERT_EQ(frame.rgb.cols, 160);
    ASSERT_EQ(frame.rgb.rows, 120);
    ASSERT_EQ(frame.rgb.type(), CV_8UC3);
    EXPECT_FALSE(frame.odometry.has_value());
    ++n;
  }
  EXPECT_EQ(n, 111);
  // Frame 7 is 0000007.jpg, in RGB order.
  auto again = OpenImageFolderSource(dir, "");
  for (int i = 0; i <= 7; ++i) ASSERT_TRUE(again->Next(frame));
  cv::Mat bgr = cv::imread(dir + "/0000007.jpg", cv::IMREAD_COLOR);
  cv::Mat rgb;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(rgb, frame.rgb, cv::NORM_INF), 0.0);
}

// A folder of `n` small PNGs named out of lexical order (img1, img2, ..., img10, ...); image i
// is filled with colour (i, 2i, 3i) in RGB.
fs::path MakeImageFolder(const std::string& name, int n, cv::Size size = {8, 6}) {
  const fs::path dir = testing::TestDir(name);
  for (int i = 0; i < n; ++i) {
    const cv::Mat bgr(size, CV_8UC3, cv::Scalar(3 * i, 2 * i, i));
    cv::imwrite((dir / ("img" + std::to_string(i + 1) + ".png")).string(), bgr);
  }
  std::ofstream(dir / "readme.txt") << "not an image\n";
  return dir;
}

void WriteText(const fs::path& path, const std::string& text) { std::ofstream(path) << text; }

TEST(ImageFolderSourceTest, ImageFolderInNaturalOrderWithOdometry) {
  const fs::path dir = MakeImageFolder("frame-source-images", 12);
  const fs::path csv = dir / "odometry.csv";
  std::string text = "frame, timestamp ,x,y,z,yaw,quality\r\n";
  for (int i = 0; i < 12; ++i) {
    text += std::to_string(i + 1) + "," + std::to_string(5 + 0.2 * i) + "," + std::to_string(i) + ".5," +
            std::to_string(-i) + ",1.25," + std::to_string(0.1 * i) + ",good\r\n";
  }
  WriteText(csv, text + "\n");
  auto source = OpenImageFolderSource(dir.string(), csv.string());
  EXPECT_NEAR(source->frame_rate_hz(), 5.0, 1e-6);
  Frame frame;
  int n = 0;
  while (source->Next(frame)) {
    ASSERT_EQ(frame.rgb.size(), cv::Size(8, 6));
    const cv::Vec3b px = frame.rgb.at<cv::Vec3b>(3, 4);
    EXPECT_EQ(px, cv::Vec3b(uchar(n), uchar(2 * n), uchar(3 * n))) << "img" << n + 1 << ", RGB";
    EXPECT_NEAR(frame.timestamp, 5 + 0.2 * n, 1e-9);
    ASSERT_TRUE(frame.odometry.has_value());
    EXPECT_FLOAT_EQ((*frame.odometry)[0], float(n) + 0.5f);
    EXPECT_FLOAT_EQ((*frame.odometry)[1], float(-n));
    EXPECT_FLOAT_EQ((*frame.odometry)[2], 1.25f);
    EXPECT_NEAR((*frame.odometry)[3], 0.1 * n, 1e-6);
    ++n;
  }
  EXPECT_EQ(n, 12);

  // Without z, timestamps or frame: z = 0, timestamps from the given rate.
  text = "yaw,y,x\n";
  for (int i = 0; i < 12; ++i) text += "0.5,1," + std::to_string(i) + "\n";
  WriteText(csv, text);
  source = OpenImageFolderSource(dir.string(), csv.string(), 4.0);
  EXPECT_EQ(source->frame_rate_hz(), 4.0);
  for (int i = 0; i < 12; ++i) {
    ASSERT_TRUE(source->Next(frame));
    EXPECT_EQ(frame.timestamp, i / 4.0);
    EXPECT_EQ(*frame.odometry, Eigen::Vector4f(float(i), 1, 0, 0.5f));
  }
}

// Velocity odometry: vx, vy (m/s) and vyaw (rad/s) in the body frame instead of poses.
TEST(ImageFolderSourceTest, ImageFolderWithVelocityOdometry) {
  const fs::path dir = MakeImageFolder("frame-source-velocity", 4);
  WriteText(dir / "v.csv", "timestamp,vx,vy,vyaw\n0,0.5,0,0.1\n0.1,0.6,0.05,0.2\n0.2,0.7,0,0\n0.3,0.8,0,-0.1\n");
  auto source = OpenImageFolderSource(dir.string(), (dir / "v.csv").string());
  Frame frame;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(source->Next(frame));
    EXPECT_FALSE(frame.odometry.has_value());
    ASSERT_TRUE(frame.velocity.has_value());
    EXPECT_FLOAT_EQ((*frame.velocity)[0], 0.5f + 0.1f * float(i));
  }
  EXPECT_FLOAT_EQ((*frame.velocity)[2], -0.1f);
  WriteText(dir / "bad.csv", "timestamp,vx,vyaw\n0,1,2\n");
  try {
    OpenImageFolderSource(dir.string(), (dir / "bad.csv").string());
    FAIL();
  } catch (const DataError& e) {
    EXPECT_NE(std::string(e.what()).find("column vy: missing from the header"), std::string::npos) << e.what();
  }
}

TEST(ImageFolderSourceTest, BadOdometryCsvsNameFileLineAndColumn) {
  const fs::path dir = MakeImageFolder("frame-source-badcsv", 3);
  const fs::path csv = dir / "odometry.csv";
  auto error = [&](const std::string& text) {
    WriteText(csv, text);
    return ErrorOf<DataError>([&] { OpenImageFolderSource(dir.string(), csv.string()); });
  };
  ExpectOneLineWith(error("x,y,z\n0,0,0\n1,0,0\n2,0,0\n"), {csv.string(), "line 1", "column yaw", "missing"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,zero,0\n2,0,0\n"),
                    {csv.string(), "line 3", "column y", "'zero' is not a finite number"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0\n2,0,0\n"), {csv.string(), "line 3", "column yaw", "missing"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0,0\n"), {csv.string(), "line 3", "2 rows", "3 images"});
  ExpectOneLineWith(error("x,y,yaw\n0,0,0\n1,0,0\n2,0,0\n3,0,0\n"),
                    {csv.string(), "line 5", "more rows than the 3 images"});
  ExpectOneLineWith(error("x,y,yaw,frame\n0,0,0,0\n1,0,0,2\n2,0,0,3\n"),
                    {csv.string(), "line 3", "column frame", "expected 1"});
  ExpectOneLineWith(error("x,y,yaw,time\n0,0,0,1\n1,0,0,1\n2,0,0,3\n"),
                    {csv.string(), "line 3", "column time", "not after"});
  ExpectOneLineWith(error(""), {csv.string(), "line 1", "no header"});
  const fs::path missing = dir / "nope.csv";
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource(dir.string(), missing.string()); }),
                    {missing.string(), "cannot be opened"});
}

TEST(ImageFolderSourceTest, BadImageFoldersAreDataErrors) {
  const fs::path empty = testing::TestDir("frame-source-empty");
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource(empty.string(), ""); }),
                    {empty.string(), "no .png, .jpg or .jpeg"});
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource((empty / "none").string(), ""); }),
                    {(empty / "none").string(), "no such folder"});

  // A frame of another size fails when it is reached, naming it.
  const fs::path dir = MakeImageFolder("frame-source-sizes", 3);
  cv::imwrite((dir / "img3.png").string(), cv::Mat(7, 8, CV_8UC3, cv::Scalar(1, 2, 3)));
  auto source = OpenImageFolderSource(dir.string(), "");
  Frame frame;
  ASSERT_TRUE(source->Next(frame));
  ASSERT_TRUE(source->Next(frame));
  ExpectOneLineWith(ErrorOf<DataError>([&] { source->Next(frame); }),
                    {(dir / "img3.png").string(), "8x7", "img1.png is 8x6"});

  // A file that is not really an image.
  const fs::path broken = MakeImageFolder("frame-source-broken", 2);
  WriteText(broken / "img1.png", "garbage");
  ExpectOneLineWith(ErrorOf<DataError>([&] { OpenImageFolderSource(broken.string(), ""); }),
                    {(broken / "img1.png").string(), "cannot be decoded"});

  // One broken midway is an error when it is reached, not a repeat of the frame before.
  const fs::path midway = MakeImageFolder("frame-source-broken-midway", 3);
  WriteText(midway / "img2.png", "garbage");
  auto s = OpenImageFolderSource(midway.string(), "");
  ASSERT_TRUE(s->Next(frame));
  ExpectOneLineWith(ErrorOf<DataError>([&] { s->Next(frame); }), {(midway / "img2.png").string(), "cannot be decoded"});
}
// Damaged images (issue 25): OpenCV decoded a JPEG truncated to 50-90 % or with a flipped byte
// partly and returned it, and printed libpng's or libjpeg's line beside; no size was capped.

void WriteAll(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

// A camera-like frame (smooth shapes and noise): most of a JPEG is then entropy-coded data.
cv::Mat CameraLikeFrame(cv::Size size) {
  cv::Mat bgr(size, CV_8UC3);
  cv::RNG rng(25);
  rng.fill(bgr, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(bgr, bgr, cv::Size(5, 5), 1.5);
  cv::rectangle(bgr, {size.width / 4, size.height / 4, size.width / 3, size.height / 2}, {40, 120, 200}, -1);
  return bgr;
}

// A folder of one image, `bytes` as img1.<ext>; the error opening it ("" when it opens).
std::string OpenError(const std::string& name, const std::string& ext, const std::string& bytes) {
  const fs::path dir = testing::TestDir(name);
  WriteAll(dir / ("img1." + ext), bytes);
  return ErrorOf<DataError>([&] { OpenImageFolderSource(dir.string(), ""); });
}

std::string Encoded(const std::string& ext, const cv::Mat& bgr) {
  std::vector<uchar> out;
  EXPECT_TRUE(cv::imencode("." + ext, bgr, out));
  return std::string(out.begin(), out.end());
}

// The bitwise CRC-32 of PNG chunks (ISO 3309).
uint32_t Crc32(const std::string& bytes) {
  uint32_t c = 0xFFFFFFFFu;
  for (const char b : bytes) {
    c ^= static_cast<uint8_t>(b);
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}
void PutBigEndian(std::string& bytes, size_t at, uint32_t v, int n) {
  for (int k = 0; k < n; ++k) bytes[at + k] = static_cast<char>(v >> (8 * (n - 1 - k)));
}

// The checked decoders give what OpenCV's IMREAD_COLOR gives, for each layout OpenCV writes.
TEST(ImageFolderSourceTest, DecodesEveryLayoutAsOpenCvDoes) {
  const cv::Mat bgr = CameraLikeFrame({40, 30});
  cv::Mat gray, bgra, wide;
  cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
  cv::cvtColor(bgr, bgra, cv::COLOR_BGR2BGRA);
  bgr.convertTo(wide, CV_16UC3, 257.0);
  const struct {
    const char* name;
    const cv::Mat& image;
    std::vector<int> params;
  } cases[] = {
      {"bgr.png", bgr, {}},
      {"gray.png", gray, {}},
      {"bgra.png", bgra, {}},
      {"16bit.png", wide, {}},
      {"bilevel.png", gray, {cv::IMWRITE_PNG_BILEVEL, 1}},
      {"bgr.jpg", bgr, {}},
      {"gray.jpg", gray, {}},
      {"progressive.jpg", bgr, {cv::IMWRITE_JPEG_PROGRESSIVE, 1}},
      {"restarts.jpg", bgr, {cv::IMWRITE_JPEG_RST_INTERVAL, 2}},
  };
  for (const auto& c : cases) {
    const fs::path dir = testing::TestDir(std::string("image-layout-") + c.name);
    ASSERT_TRUE(cv::imwrite((dir / c.name).string(), c.image, c.params)) << c.name;
    auto source = OpenImageFolderSource(dir.string(), "");
    Frame frame;
    ASSERT_TRUE(source->Next(frame)) << c.name;
    cv::Mat want;
    cv::cvtColor(cv::imread((dir / c.name).string(), cv::IMREAD_COLOR), want, cv::COLOR_BGR2RGB);
    EXPECT_EQ(cv::norm(want, frame.rgb, cv::NORM_INF), 0.0) << c.name;
  }
}

TEST(ImageFolderSourceTest, TruncatedJpegsAndPngsAreRefusedNamingTheFile) {
  const cv::Mat frame = CameraLikeFrame({160, 120});
  for (const std::string ext : {"jpg", "png"}) {
    const std::string whole = Encoded(ext, frame);
    EXPECT_EQ(OpenError("image-whole-" + ext, ext, whole), "");
    for (const double keep : {0.5, 0.7, 0.9, 0.99}) {
      const std::string name = "image-truncated-" + ext;
      const std::string m = OpenError(name, ext, whole.substr(0, size_t(keep * double(whole.size()))));
      ExpectOneLineWith(m,
                        {(testing::TestDir(name) / ("img1." + ext)).string() + ": image: cannot be decoded: corrupt ",
                         ext == "jpg" ? "JPEG: Premature end of JPEG file" : "PNG: truncated"});
    }
  }
}

TEST(ImageFolderSourceTest, PngsWithAnyByteFlippedAreRefused) {
  const std::string whole = Encoded("png", CameraLikeFrame({32, 24}));
  int refused = 0;
  for (size_t i = 0; i < whole.size(); ++i) {
    std::string damaged = whole;
    damaged[i] = static_cast<char>(damaged[i] ^ 0x10);
    const std::string m = OpenError("image-png-flipped", "png", damaged);
    refused += m.find("img1.png: image: cannot be decoded: ") != std::string::npos;
  }
  EXPECT_EQ(refused, int(whole.size())) << "every chunk has a CRC, and the signature is checked";
  std::string damaged = whole;
  damaged[whole.size() / 2] ^= 0x10;  // in the pixels (IDAT)
  ExpectOneLineWith(OpenError("image-png-flipped", "png", damaged),
                    {"img1.png: image: cannot be decoded: corrupt PNG: IDAT: "});
}

// JPEG has no checksums: a flipped byte in the entropy-coded data is seen only where it breaks
// the Huffman codes' structure, as libjpeg's warnings (corrupt data, a bad code; OpenCV printed
// them and used the image), which refuse the file here. A flip in a coefficient's raw bits
// decodes whole to other pixels, undetectable in this format.
TEST(ImageFolderSourceTest, JpegsWithAByteFlippedAreRefusedWhenLibjpegSeesIt) {
  const std::string whole = Encoded("jpg", CameraLikeFrame({160, 120}));
  const size_t scan = whole.find("\xFF\xDA");  // start of scan: the entropy-coded data follows
  ASSERT_NE(scan, std::string::npos);
  for (const int mask : {0x10, 0xFF}) {
    int refused = 0, flips = 0, corrupt_data = 0;
    for (size_t i = scan + 14; i + 2 < whole.size(); i += 3) {
      std::string damaged = whole;
      damaged[i] = static_cast<char>(damaged[i] ^ mask);
      ++flips;
      const std::string m = OpenError("image-jpg-flipped", "jpg", damaged);
      if (m.empty()) continue;
      ++refused;
      ExpectOneLineWith(m, {"img1.jpg: image: cannot be decoded: corrupt JPEG: "});
      corrupt_data += m.find("Corrupt JPEG data") != std::string::npos;
    }
    // Measured: 625 of 2649 single-bit flips (mask 0x10), 1154 of 2649 whole bytes (0xFF).
    std::printf("mask 0x%02x: %d of %d flips refused, %d as corrupt data\n", mask, refused, flips, corrupt_data);
    EXPECT_GE(refused, flips / 8) << "mask " << mask;
    EXPECT_GT(corrupt_data, 0) << "mask " << mask;
  }
}

// A PNG's or JPEG's header states its size: above the flights' 4096 pixels a side it is refused
// before any pixel is allocated (a 875 KB PNG of 30000x30000 took 6.2 GB).
TEST(ImageFolderSourceTest, ImagesLargerThanFramesMayBeAreRefusedFromTheirHeader) {
  std::string png = Encoded("png", CameraLikeFrame({8, 6}));
  PutBigEndian(png, 16, 30000, 4);  // IHDR: width, height, then its CRC over type and data
  PutBigEndian(png, 20, 30000, 4);
  PutBigEndian(png, 29, Crc32(png.substr(12, 17)), 4);
  ExpectOneLineWith(OpenError("image-huge-png", "png", png), {"img1.png: image: cannot be decoded: 30000x30000 pixels, "
                                                              "more than the 4096 pixels a side that frames may have"});
  std::string jpg = Encoded("jpg", CameraLikeFrame({8, 6}));
  const size_t sof = jpg.find("\xFF\xC0");  // baseline frame header: length, precision, height, width
  ASSERT_NE(sof, std::string::npos);
  PutBigEndian(jpg, sof + 5, 4097, 2);
  PutBigEndian(jpg, sof + 7, 5000, 2);
  ExpectOneLineWith(OpenError("image-huge-jpg", "jpg", jpg),
                    {"img1.jpg: image: cannot be decoded: 5000x4097 pixels, more than the 4096 pixels a side"});
  // A file too large for any frame is not read at all (a sparse file: no disk taken).
  const fs::path big = testing::TestDir("image-huge-file") / "img1.png";
  WriteAll(big, png);
  fs::resize_file(big, 300ull << 20);
  ExpectOneLineWith(
      ErrorOf<DataError>([&] { OpenImageFolderSource(big.parent_path().string(), ""); }),
      {big.string() + ": image: 314572800 bytes, more than the 268435456 an image of frames' size may take"});
  // 4096 itself is allowed.
  EXPECT_EQ(OpenError("image-side-4096", "png", Encoded("png", cv::Mat(4096, 2, CV_8UC3, cv::Scalar(1, 2, 3)))), "");
}

}  // namespace
}  // namespace lslam
