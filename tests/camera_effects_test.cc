// Domain randomisation's camera model (lib/latentslam/synth/camera_effects.h): its arithmetic on
// known images, its draws, and a flight rendered with it.
#include "latentslam/synth/camera_effects.h"

#include <gtest/gtest.h>

#include <cmath>

namespace lslam::synth {
namespace {

cv::Mat Gray(int value) { return cv::Mat(16, 16, CV_8UC3, cv::Scalar(value, value, value)); }

CameraEffects Identity() { return CameraEffects{}; }

TEST(CameraEffectsTest, TheIdentityLeavesTheImage) {
  cv::Mat im(16, 16, CV_8UC3);
  cv::randu(im, 0, 256);
  const cv::Mat before = im.clone();
  ApplyCameraEffects(Identity(), 0, 1, im);
  EXPECT_EQ(cv::norm(im, before, cv::NORM_INF), 0);
}

// out = round(255 * clamp(in / 255 * gain * channel gain) ^ gamma): 100 at gain 1.5 and channel
// gains 1.2, 1, 0.8 is 180, 150, 120; with gamma 2, 255 * (150/255)^2 = 88.2 -> 88 in the middle;
// 200 * 1.5 saturates at 255.
TEST(CameraEffectsTest, GainWhiteBalanceAndToneCurveAreTheirFormula) {
  CameraEffects e = Identity();
  e.gain = 1.5;
  e.channel_gain[0] = 1.2, e.channel_gain[2] = 0.8;
  cv::Mat im = Gray(100);
  ApplyCameraEffects(e, 0, 1, im);
  EXPECT_EQ(im.at<cv::Vec3b>(3, 4), cv::Vec3b(180, 150, 120));
  e.gamma = 2;
  im = Gray(100);
  ApplyCameraEffects(e, 0, 1, im);
  EXPECT_EQ(im.at<cv::Vec3b>(0, 0)[1], 88);
  im = Gray(200);
  ApplyCameraEffects(e, 0, 1, im);
  EXPECT_EQ(im.at<cv::Vec3b>(0, 0)[1], 255);
  // The exposure drift multiplies the gain by exp(drift): log(2/1.5) makes it 2, 100 -> 200.
  e = Identity();
  e.gain = 1.5;
  im = Gray(100);
  ApplyCameraEffects(e, std::log(2.0 / 1.5), 1, im);
  EXPECT_EQ(im.at<cv::Vec3b>(5, 5)[0], 200);
}

// 16 x 16 x 3 = 768 samples of noise sd 5 on mid-grey (no clipping): the sample sd is within
// 5 * (1 +- 4.5 / sqrt(2 * 768)) = 5 +- 0.57 (4.5 standard errors), rounding to integers adding
// 1/12 to the variance (sd 5.008).
TEST(CameraEffectsTest, NoiseHasItsStandardDeviation) {
  CameraEffects e = Identity();
  e.noise = 5;
  cv::Mat im = Gray(128);
  ApplyCameraEffects(e, 0, 42, im);
  cv::Scalar mean, sd;
  cv::meanStdDev(im.reshape(1), mean, sd);
  EXPECT_NEAR(sd[0], 5.008, 0.57);
  EXPECT_NEAR(mean[0], 128, 4.5 * 5 / std::sqrt(768.0));
}

TEST(CameraEffectsTest, BlurAndJpegChangeAnEdgeButNotAFlatImage) {
  CameraEffects e = Identity();
  e.blur_px = 1.0;
  e.jpeg_quality = 50;
  cv::Mat flat = Gray(90);
  ApplyCameraEffects(e, 0, 1, flat);
  EXPECT_LE(cv::norm(flat, Gray(90), cv::NORM_INF), 1) << "JPEG of a flat image is flat to a level";
  cv::Mat edge = Gray(0);
  edge(cv::Rect(8, 0, 8, 16)).setTo(cv::Scalar(255, 255, 255));
  ApplyCameraEffects(e, 0, 1, edge);
  const int left = edge.at<cv::Vec3b>(8, 7)[0], right = edge.at<cv::Vec3b>(8, 8)[0];
  EXPECT_GT(left, 20) << "blur spreads the edge";
  EXPECT_LT(right, 235);
}

// Draws are within the options' ranges, the same for the same seed, and differ between seeds.
TEST(CameraEffectsTest, DrawsAreWithinTheirRangesAndDeterministic) {
  const CameraEffectsOptions o;
  double gains = 0;
  for (uint64_t seed = 1; seed <= 50; ++seed) {
    const CameraEffects e = DrawCameraEffects(o, seed);
    EXPECT_GE(e.gain, o.gain_min);
    EXPECT_LE(e.gain, o.gain_max);
    for (double g : e.channel_gain) EXPECT_NEAR(g, 1, o.white_balance);
    EXPECT_GE(e.gamma, o.gamma_min);
    EXPECT_LE(e.gamma, o.gamma_max);
    EXPECT_LE(e.noise, o.noise_max);
    EXPECT_LE(e.blur_px, o.blur_max_px);
    EXPECT_GE(e.jpeg_quality, o.jpeg_quality_min);
    EXPECT_LE(e.jpeg_quality, 100);
    EXPECT_GE(e.hfov_deg, o.hfov_min_deg);
    EXPECT_LE(e.hfov_deg, o.hfov_max_deg);
    gains += e.gain;
  }
  EXPECT_EQ(DrawCameraEffects(o, 3).gain, DrawCameraEffects(o, 3).gain);
  EXPECT_NE(DrawCameraEffects(o, 3).gain, DrawCameraEffects(o, 4).gain);
  EXPECT_NE(gains / 50, DrawCameraEffects(o, 1).gain) << "not one value for every flight";
}

}  // namespace
}  // namespace lslam::synth
