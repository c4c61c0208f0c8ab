// Domain randomisation for synthetic flights: what a real camera does to the rendered image, drawn
// per flight (and drifting per frame), so that a model trained on the synthetic lab sees the
// variety of real footage (Tobin et al., "Domain randomization for transferring deep neural
// networks from simulation to the real world", IROS 2017): exposure and gain, the light's colour
// and the white balance, the tone curve, sensor noise, defocus or motion blur, JPEG compression,
// and the field of view (which the renderer takes, drawn here too). Off by default and in the
// existing presets; on in the lab-train-dr presets (docs/synth.md).
#pragma once

#include <cstdint>

#include <opencv2/core.hpp>

#include "latentslam/util/config.h"

namespace lslam::synth {

struct CameraEffectsOptions {
  bool enabled = false;
  double gain_min = 0.6, gain_max = 1.5;        // exposure x gain, on linear intensity
  double exposure_drift = 0.03;                 // per-frame random walk of the log gain (auto exposure), sd
  double white_balance = 0.15;                  // each channel's gain within 1 +- this (light colour, white balance)
  double gamma_min = 0.8, gamma_max = 1.25;     // the tone curve: out = in^gamma (in [0, 1])
  double noise_max = 6.0;                       // extra sensor noise, sd in 8-bit levels, drawn in [0, max]
  double blur_max_px = 1.2;                     // Gaussian blur sd in pixels, drawn in [0, max] (0: sharp)
  int jpeg_quality_min = 40;                    // JPEG round trip at a quality drawn in [min, 100] (100: none)
  double hfov_min_deg = 60, hfov_max_deg = 90;  // the field of view, drawn per flight
};

template <class V>
void VisitFields(V& v, CameraEffectsOptions& o) {
  v("enabled", o.enabled);
  v("gain_min", o.gain_min, config::Between(0.05, 20));
  v("gain_max", o.gain_max, config::Between(0.05, 20));
  v("exposure_drift", o.exposure_drift, config::Between(0, 1));
  v("white_balance", o.white_balance, config::Between(0, 0.9));
  v("gamma_min", o.gamma_min, config::Between(0.2, 5));
  v("gamma_max", o.gamma_max, config::Between(0.2, 5));
  v("noise_max", o.noise_max, config::Between(0, 50));
  v("blur_max_px", o.blur_max_px, config::Between(0, 10));
  v("jpeg_quality_min", o.jpeg_quality_min, config::Between(1, 100));
  v("hfov_min_deg", o.hfov_min_deg, config::Between(10, 150));
  v("hfov_max_deg", o.hfov_max_deg, config::Between(10, 150));
}

// One flight's draw: what every frame of it gets (the gain drifts from frame to frame).
struct CameraEffects {
  double gain = 1;
  double channel_gain[3] = {1, 1, 1};
  double gamma = 1;
  double noise = 0;  // sd, 8-bit levels
  double blur_px = 0;
  int jpeg_quality = 100;
  double hfov_deg = 70;
};

// The flight's effects from `seed`, uniformly within the options' ranges (each range's min at most
// its max: CheckSynthConfig). Deterministic.
CameraEffects DrawCameraEffects(const CameraEffectsOptions& options, uint64_t seed);

// Applies `e` to an RGB image in place, with `log_gain_drift` added to the log gain and
// `noise_seed` varying the noise: out = 255 * clamp(in / 255 * gain * channel_gain) ^ gamma,
// then noise, blur and the JPEG round trip, each skipped when it is the identity.
void ApplyCameraEffects(const CameraEffects& e, double log_gain_drift, uint64_t noise_seed, cv::Mat& rgb);

}  // namespace lslam::synth
