#include "latentslam/train/training_plots.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "latentslam/util/png_file.h"

namespace lslam::train {

void WriteLossCurves(const std::filesystem::path& png, const std::vector<CurvePoint>& train,
                     const std::vector<CurvePoint>& validation) {
  const int w = 800, h = 480, left = 70, right = 20, top = 30, bottom = 50;
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  double x_max = 1, y_min = 1e300, y_max = -1e300;
  for (const auto* series : {&train, &validation}) {
    for (const auto& p : *series) {
      if (!(p.value > 0)) continue;
      x_max = std::max(x_max, p.step);
      y_min = std::min(y_min, std::log10(p.value));
      y_max = std::max(y_max, std::log10(p.value));
    }
  }
  if (y_min > y_max) y_min = 0, y_max = 1;
  if (y_max - y_min < 0.1) y_max = y_min + 0.1;
  const auto px = [&](const CurvePoint& p) {
    const double x = left + (w - left - right) * p.step / x_max;
    const double y = top + (h - top - bottom) * (y_max - std::log10(std::max(p.value, 1e-30))) / (y_max - y_min);
    return cv::Point(int(x), int(y));
  };
  cv::rectangle(img, {left, top}, {w - right, h - bottom}, cv::Scalar(0, 0, 0), 1);
  for (int k = 0; k <= 5; ++k) {  // six labelled levels, evenly spaced on the log axis
    const double v = std::pow(10.0, y_min + (y_max - y_min) * k / 5.0);
    const cv::Point p = px({0, v});
    cv::line(img, {left, p.y}, {w - right, p.y}, cv::Scalar(225, 225, 225), 1);
    cv::putText(img, cv::format("%.4g", v), {4, p.y + 4}, cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(60, 60, 60), 1,
                cv::LINE_AA);
  }
  const auto draw = [&](const std::vector<CurvePoint>& s, cv::Scalar color, int thickness) {
    for (size_t i = 1; i < s.size(); ++i) cv::line(img, px(s[i - 1]), px(s[i]), color, thickness, cv::LINE_AA);
    if (s.size() == 1) cv::circle(img, px(s[0]), 3, color, cv::FILLED);
  };
  draw(train, cv::Scalar(200, 120, 40), 1);
  draw(validation, cv::Scalar(40, 40, 220), 2);
  cv::putText(img, "free energy per sequence: train (blue), validation (red)", {left, 20},
              cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(img, cv::format("step (0 ... %.0f)", x_max), {w / 2 - 60, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePngAtomically(png, img);
}

void WriteReconstructions(const std::filesystem::path& png, const torch::Tensor& frames,
                          const torch::Tensor& reconstructions, const torch::Tensor& predictions,
                          int observed, const ModelOptions& m) {
  const int64_t seqs = frames.size(0), steps = frames.size(1), s = m.image_size;
  const int scale = s < 96 ? 2 : 1, cell = int(s) * scale + 2;
  cv::Mat img(int(seqs) * (3 * cell + 8) + 20, int(steps) * cell + 90, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto to_image = [&](const torch::Tensor& chw) {
    const auto u8 = (chw * m.pixel_std + m.pixel_mean).mul(255.0).clamp(0, 255).to(torch::kUInt8)
                        .permute({1, 2, 0}).contiguous();
    cv::Mat rgb{int(s), int(s), CV_8UC3, u8.data_ptr<uint8_t>()}, bgr, big;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, big, {int(s) * scale, int(s) * scale}, 0, 0, cv::INTER_NEAREST);
    return big;
  };
  const char* labels[3] = {"frame", "recon", "predict"};
  for (int64_t b = 0; b < seqs; ++b) {
    const torch::Tensor rows[3] = {frames[b], reconstructions[b], predictions[b]};
    for (int r = 0; r < 3; ++r) {
      const int y = 20 + int(b) * (3 * cell + 8) + r * cell;
      cv::putText(img, labels[r], {4, y + cell / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
      for (int64_t t = 0; t < steps; ++t) {
        to_image(rows[r][t].detach()).copyTo(img(cv::Rect(88 + int(t) * cell, y, int(s) * scale, int(s) * scale)));
      }
    }
    // Mark where the prediction stops seeing frames.
    const int x = 88 + observed * cell - 1, y0 = 20 + int(b) * (3 * cell + 8) + 2 * cell;
    cv::line(img, {x, y0}, {x, y0 + cell}, cv::Scalar(0, 0, 230), 2);
  }
  cv::putText(img, cv::format("open-loop prediction after %d observed steps (red line)", observed), {4, 14},
              cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePngAtomically(png, img);
}

}  // namespace lslam::train
