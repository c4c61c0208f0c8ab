#include "latentslam/slam/visual_odometry.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <opencv2/imgproc.hpp>

#include "latentslam/source/capture_source.h"
#include "latentslam/source/flight_source.h"
#include "latentslam/source/image_folder_source.h"
#include "latentslam/util/errors.h"

namespace lslam {
namespace {

constexpr int kWidth = 200;
constexpr int kHeight = 100;

// A wide random texture, smoothed a little so neighbouring columns are related as in a photo.
cv::Mat Texture() {
  cv::Mat t(kHeight, kWidth + 100, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(t, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(t, t, cv::Size(5, 5), 1.0);
  return t;
}

// The view of the texture with the scene moved `shift` pixels to the right.
cv::Mat View(const cv::Mat& texture, int shift) { return texture(cv::Rect(50 - shift, 0, kWidth, kHeight)).clone(); }

double RadPerPixel(const VisualOdometryOptions& o, int width) { return o.field_of_view_deg * kPi / 180.0 / width; }

TEST(VisualOdometryTest, FirstAndIdenticalFramesGiveNoMotion) {
  VisualOdometry vo(VisualOdometryOptions{});
  const cv::Mat t = Texture();
  for (int i = 0; i < 3; ++i) {
    const Motion m = vo.Step(View(t, 0));
    EXPECT_EQ(m.forward_m, 0.0);
    EXPECT_EQ(m.left_m, 0.0);
    EXPECT_EQ(m.yaw_rad, 0.0);
  }
}

TEST(VisualOdometryTest, HorizontalShiftIsARotationOfShiftTimesFovOverWidth) {
  const VisualOdometryOptions o;
  const cv::Mat t = Texture();
  for (const int k : {1, 7, 25, -4, -30}) {
    VisualOdometry vo(o);
    vo.Step(View(t, 0));
    const Motion m = vo.Step(View(t, k));
    // The scene moving right means the camera turned left: counter-clockwise, positive.
    EXPECT_EQ(vo.rotation_shift(), k);
    EXPECT_NEAR(m.yaw_rad, k * RadPerPixel(o, kWidth), 1e-12) << "shift " << k;
    EXPECT_EQ(m.left_m, 0.0);
    EXPECT_NEAR(m.forward_m, 0.0, 1e-6) << "a pure shift matches exactly";
  }
  // Shifts beyond max_shift_px are not searched.
  VisualOdometryOptions narrow = o;
  narrow.max_shift_px = 3;
  VisualOdometry vo(narrow);
  vo.Step(View(t, 0));
  EXPECT_LE(std::fabs(vo.Step(View(t, 10)).yaw_rad), 3 * RadPerPixel(o, kWidth) + 1e-12);
}

TEST(VisualOdometryTest, RotationRegionAloneDecidesTheTurn) {
  VisualOdometryOptions o;
  o.rotation_region.x_min = 0.5;  // right half only
  o.rotation_region.y_max = 0.5;  // top half only
  o.max_shift_px = 30;
  const cv::Mat t = Texture();
  VisualOdometry vo(o);
  vo.Step(View(t, 0));
  cv::Mat next = View(t, 6);
  next(cv::Rect(0, kHeight / 2, kWidth, kHeight / 2)).setTo(cv::Scalar(0, 0, 0));  // outside
  const Motion m = vo.Step(next);
  EXPECT_NEAR(m.yaw_rad, 6 * RadPerPixel(o, kWidth), 1e-12);
  EXPECT_GT(m.forward_m, 0.0) << "the translation region (whole image) did change";
}

TEST(VisualOdometryTest, TranslationIsScaledDifferenceCappedAtMax) {
  const cv::Mat dark(kHeight, kWidth, CV_8UC3, cv::Scalar(100, 100, 100));
  const cv::Mat light(kHeight, kWidth, CV_8UC3, cv::Scalar(120, 120, 120));
  VisualOdometryOptions o;
  o.translation_scale_m = 1.0;
  o.max_translation_m = 1.0;
  VisualOdometry vo(o);
  vo.Step(dark);
  Motion m = vo.Step(light);
  EXPECT_NEAR(m.forward_m, 20.0 / 255.0, 1e-6);
  EXPECT_EQ(m.yaw_rad, 0.0) << "a flat image: every shift ties, no turn";
  EXPECT_NEAR(vo.translation_difference(), 20.0 / 255.0, 1e-6);

  o.translation_scale_m = 8.0;
  o.max_translation_m = 0.2;
  VisualOdometry capped(o);
  capped.Step(dark);
  EXPECT_EQ(capped.Step(light).forward_m, 0.2);
}

TEST(VisualOdometryTest, NewImageSizeRestarts) {
  VisualOdometry vo(VisualOdometryOptions{});
  const cv::Mat t = Texture();
  vo.Step(View(t, 0));
  cv::Mat small;
  cv::resize(View(t, 5), small, cv::Size(kWidth / 2, kHeight / 2));
  const Motion m = vo.Step(small);
  EXPECT_EQ(m.yaw_rad, 0.0);
  EXPECT_EQ(m.forward_m, 0.0);
}

TEST(VisualOdometryTest, BadOptionsAndImagesAreErrors) {
  VisualOdometryOptions o;
  o.rotation_region.x_min = 0.6;
  o.rotation_region.x_max = 0.4;
  try {
    VisualOdometry vo(o);
    ADD_FAILURE() << "expected a ConfigError";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("visual_odometry.rotation_region"), std::string::npos);
  }
  VisualOdometry vo(VisualOdometryOptions{});
  EXPECT_THROW(vo.Step(cv::Mat()), std::invalid_argument);
  EXPECT_THROW(vo.Step(cv::Mat(10, 10, CV_8UC1, cv::Scalar(0))), std::invalid_argument);
}

TEST(VisualOdometryTest, DroneClipGivesFiniteBoundedMotion) {
  const std::string clip = std::string(LSLAM_SOURCE_DIR) + "/../shared/data/real/drone-clip/dataset_drone.mp4";
  if (!std::filesystem::exists(clip)) GTEST_SKIP() << "real sample data not found: " << clip;
  const VisualOdometryOptions o;
  auto source = OpenVideoSource(clip, cv::Rect(160, 174, 291, 218));
  VisualOdometry vo(o);
  Frame frame;
  int n = 0, turned = 0, moved = 0;
  while (source->Next(frame)) {
    const Motion m = vo.Step(frame.rgb);
    ASSERT_TRUE(std::isfinite(m.forward_m) && std::isfinite(m.yaw_rad)) << "frame " << n;
    EXPECT_GE(m.forward_m, 0.0);
    EXPECT_LE(m.forward_m, o.max_translation_m);
    EXPECT_LE(std::fabs(m.yaw_rad), o.max_shift_px * RadPerPixel(o, 291) + 1e-12);
    EXPECT_EQ(m.left_m, 0.0);
    turned += m.yaw_rad != 0;
    moved += m.forward_m > 0;
    ++n;
  }
  EXPECT_EQ(n, 152);
  EXPECT_GT(turned, 10) << "a flight with turns";
  EXPECT_GT(moved, 140) << "consecutive real frames always differ";
}

}  // namespace
}  // namespace lslam
