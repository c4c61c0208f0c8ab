#include "latentslam/synth/preview.h"

#include <opencv2/imgproc.hpp>

#include <stdexcept>
#include <string>

#include "latentslam/util/png_file.h"

namespace lslam::synth {

void WriteContactSheet(const std::filesystem::path& png, const std::vector<SampledFrame>& frames,
                       int width, int height) {
  constexpr int kCols = 4;
  const int scale = width < 120 ? 3 : 2;
  const int cw = width * scale, ch = height * scale;
  const int rows = (int(frames.size()) + kCols - 1) / kCols;
  cv::Mat sheet(std::max(1, rows) * (ch + 4), kCols * (cw + 4), CV_8UC3, cv::Scalar(40, 40, 40));
  for (size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat rgb(height, width, CV_8UC3, const_cast<uint8_t*>(frames[i].rgb.data()));
    cv::Mat bgr, big;
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    cv::resize(bgr, big, cv::Size(cw, ch), 0, 0, cv::INTER_NEAREST);
    const int x = int(i % kCols) * (cw + 4) + 2, y = int(i / kCols) * (ch + 4) + 2;
    big.copyTo(sheet(cv::Rect(x, y, cw, ch)));
    cv::putText(sheet, std::to_string(frames[i].index), {x + 4, y + 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                cv::Scalar(0, 255, 255), 1, cv::LINE_AA);
  }
  WritePngAtomically(png, sheet);
}

void WritePlan(const std::filesystem::path& png, const Scene& scene,
               const std::vector<Eigen::Vector2f>& groundtruth,
               const std::vector<Eigen::Vector2f>& odometry) {
  constexpr float kPx = 30.0f;  // pixels per metre
  // Room around the hall for odometry that drifts outside it.
  Eigen::Vector2f lo(-1, -1), hi(scene.hall.x() + 1, scene.hall.y() + 1);
  const Eigen::Vector2f origin = groundtruth.empty() ? Eigen::Vector2f::Zero() : groundtruth.front();
  for (const auto& p : odometry) {
    lo = lo.cwiseMin(p + origin - Eigen::Vector2f(0.5f, 0.5f));
    hi = hi.cwiseMax(p + origin + Eigen::Vector2f(0.5f, 0.5f));
  }
  const int w = int((hi.x() - lo.x()) * kPx), h = int((hi.y() - lo.y()) * kPx);
  cv::Mat img(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto px = [&](Eigen::Vector2f p) {  // y up in the plan
    return cv::Point(int((p.x() - lo.x()) * kPx), int((hi.y() - p.y()) * kPx));
  };
  cv::rectangle(img, px({0, 0}), px({scene.hall.x(), scene.hall.y()}), cv::Scalar(60, 60, 60), 2);
  for (const Light& l : scene.lights) {
    cv::rectangle(img, px({l.x0, l.y0}), px({l.x1, l.y1}), cv::Scalar(120, 230, 250), cv::FILLED);
  }
  for (const Box& b : scene.boxes) {
    cv::rectangle(img, px(b.min.head<2>()), px(b.max.head<2>()), cv::Scalar(215, 215, 215), cv::FILLED);
  }
  for (const Box& b : scene.rack_footprints) {
    cv::rectangle(img, px(b.min.head<2>()), px(b.max.head<2>()), cv::Scalar(90, 90, 90), 1);
  }
  for (size_t i = 1; i < odometry.size(); ++i) {
    const bool jump = (odometry[i] - odometry[i - 1]).norm() > 1.0f;  // a reset: no line
    if (!jump) cv::line(img, px(odometry[i - 1] + origin), px(odometry[i] + origin), cv::Scalar(40, 40, 220), 1, cv::LINE_AA);
  }
  for (size_t i = 1; i < groundtruth.size(); ++i) {
    cv::line(img, px(groundtruth[i - 1]), px(groundtruth[i]), cv::Scalar(40, 160, 40), 2, cv::LINE_AA);
  }
  if (!groundtruth.empty()) cv::circle(img, px(groundtruth.front()), 5, cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "ground truth", {8, 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 160, 40), 1, cv::LINE_AA);
  cv::putText(img, "odometry (from take-off)", {8, 36}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(40, 40, 220), 1, cv::LINE_AA);
  WritePngAtomically(png, img);
}

}  // namespace lslam::synth
