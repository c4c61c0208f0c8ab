#include "latentslam/synth/preview.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "latentslam/util/plot.h"
#include "latentslam/util/png_file.h"

namespace lslam::synth {

void WriteContactSheet(const std::filesystem::path& png, const std::vector<SampledFrame>& frames, int width,
                       int height) {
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

namespace {

plot::Point P(const Eigen::Vector2f& p) { return {p.x(), p.y()}; }

// The hall, its lights, boxes and racks, each kind with one legend entry.
void DrawScene(plot::Axes& ax, const Scene& scene) {
  std::string label = "light";
  for (const Light& l : scene.lights) ax.Box({l.x0, l.y0}, {l.x1, l.y1}, {250, 230, 120}, -1, std::exchange(label, ""));
  label = "box";
  for (const Box& b : scene.boxes)
    ax.Box(P(b.min.head<2>()), P(b.max.head<2>()), {215, 215, 215}, -1, std::exchange(label, ""));
  label = "rack";
  for (const Box& b : scene.rack_footprints) {
    ax.Box(P(b.min.head<2>()), P(b.max.head<2>()), {90, 90, 90}, 1, std::exchange(label, ""));
  }
  ax.Box({0, 0}, {scene.hall.x(), scene.hall.y()}, {60, 60, 60}, 2, "hall wall");
}

}  // namespace

void WritePlan(const std::filesystem::path& png, const Scene& scene, const std::vector<Eigen::Vector2f>& groundtruth,
               const std::vector<Eigen::Vector2f>& odometry) {
  // Room around the hall for odometry that drifts outside it.
  Eigen::Vector2f lo(-1, -1), hi(scene.hall.x() + 1, scene.hall.y() + 1);
  const Eigen::Vector2f origin = groundtruth.empty() ? Eigen::Vector2f::Zero() : groundtruth.front();
  for (const auto& p : odometry) {
    lo = lo.cwiseMin(p + origin - Eigen::Vector2f(0.5f, 0.5f));
    hi = hi.cwiseMax(p + origin + Eigen::Vector2f(0.5f, 0.5f));
  }
  // About 30 px per metre, within a size a screen shows whole; the legend goes to the right.
  const float px_per_m = std::clamp(30.0f, 500.0f / (hi - lo).maxCoeff(), 1000.0f / (hi - lo).maxCoeff());
  const int w = int((hi.x() - lo.x()) * px_per_m), h = int((hi.y() - lo.y()) * px_per_m);
  constexpr int kLeft = 66, kTop = 34, kBottom = 50, kLegend = 240;
  plot::Figure fig(kLeft + w + kLegend, kTop + h + kBottom);
  fig.SetTitle("synthetic flight: route over the lab plan");
  plot::Axes& ax = fig.AddAxes({kLeft, kTop, w, h});
  ax.SetLimits(lo.x(), hi.x(), lo.y(), hi.y()).SetEqualAspect(true).SetLegendOutside(true);
  ax.SetXLabel("x (m)").SetYLabel("y (m)");
  DrawScene(ax, scene);
  std::vector<plot::Point> odo;
  for (size_t i = 0; i < odometry.size(); ++i) {
    const bool reset = i > 0 && (odometry[i] - odometry[i - 1]).norm() > 1.0f;  // a jump: no line
    if (reset) odo.push_back({NAN, NAN});
    odo.push_back(P(odometry[i] + origin));
  }
  ax.Line(odo, plot::kRed, 1, "odometry (from take-off)");
  std::vector<plot::Point> gt;
  for (const auto& p : groundtruth) gt.push_back(P(p));
  ax.Line(gt, plot::kGreen, 2, "ground truth");
  if (!gt.empty()) ax.Markers({gt.front()}, plot::kBlack, plot::Marker::kCircle, 5, "take-off");
  fig.Save(png);
}

}  // namespace lslam::synth
