#include "latentslam/synth/camera_effects.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace lslam::synth {

CameraEffects DrawCameraEffects(const CameraEffectsOptions& o, uint64_t seed) {
  std::mt19937_64 rng(seed ^ 0x9e3779b97f4a7c15ull);
  std::uniform_real_distribution<double> unit(0, 1);
  const auto uniform = [&](double lo, double hi) { return lo + (hi - lo) * unit(rng); };
  CameraEffects e;
  // Gain and gamma log-uniform: as many flights darker as brighter.
  e.gain = std::exp(uniform(std::log(o.gain_min), std::log(o.gain_max)));
  for (double& g : e.channel_gain) g = uniform(1 - o.white_balance, 1 + o.white_balance);
  e.gamma = std::exp(uniform(std::log(o.gamma_min), std::log(o.gamma_max)));
  e.noise = uniform(0, o.noise_max);
  e.blur_px = uniform(0, o.blur_max_px);
  e.jpeg_quality = int(std::lround(uniform(o.jpeg_quality_min, 100)));
  e.hfov_deg = uniform(o.hfov_min_deg, o.hfov_max_deg);
  return e;
}

void ApplyCameraEffects(const CameraEffects& e, double log_gain_drift, uint64_t noise_seed, cv::Mat& rgb) {
  CV_Assert(rgb.type() == CV_8UC3 && rgb.isContinuous());
  // The tone curve as one lookup table per channel.
  const double gain = e.gain * std::exp(log_gain_drift);
  uint8_t lut[3][256];
  for (int k = 0; k < 3; ++k) {
    for (int x = 0; x < 256; ++x) {
      const double v = std::clamp(x / 255.0 * gain * e.channel_gain[k], 0.0, 1.0);
      lut[k][x] = uint8_t(std::lround(255.0 * std::pow(v, e.gamma)));
    }
  }
  uint8_t* p = rgb.data;
  const size_t n = rgb.total();
  for (size_t i = 0; i < n; ++i, p += 3) {
    for (int k = 0; k < 3; ++k) p[k] = lut[k][p[k]];
  }
  if (e.noise > 0) {
    std::mt19937_64 rng(noise_seed);
    std::normal_distribution<float> normal(0, float(e.noise));
    p = rgb.data;
    for (size_t i = 0; i < 3 * n; ++i) p[i] = uint8_t(std::clamp(std::lround(p[i] + normal(rng)), 0L, 255L));
  }
  if (e.blur_px > 0.05) cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), e.blur_px);
  if (e.jpeg_quality < 100) {
    std::vector<uint8_t> bytes;
    cv::Mat bgr;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, e.jpeg_quality});
    cv::cvtColor(cv::imdecode(bytes, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
  }
}

}  // namespace lslam::synth
