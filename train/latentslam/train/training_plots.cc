#include "latentslam/train/training_plots.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "latentslam/util/plot.h"
#include "latentslam/util/png_file.h"

namespace lslam::train {

namespace {

// One panel: `key` of the training rows (per logged step) and `val_key` of the validation rows
// (per epoch, drawn over them with dots so that a single validation still shows).
void LossPanel(plot::Figure& fig, plot::PixelRect cell, const std::vector<nlohmann::json>& rows, const std::string& key,
               const std::string& title) {
  std::vector<plot::Point> train, validation;
  for (const auto& row : rows) {
    const bool val = row.contains("val_" + key);
    const std::string k = val ? "val_" + key : key;
    if (row.contains("step") && row.contains(k))
      (val ? validation : train).push_back({row["step"].get<double>(), row[k].get<double>()});
  }
  plot::Axes& ax = fig.AddAxes(plot::DataArea(cell));
  ax.SetTitle(title).SetGrid(true).SetXLabel("step").SetYLabel(key + " per sequence");
  ax.Line(train, plot::kBlue, 1, "train");
  ax.Line(validation, plot::kRed, 2, "validation");
  ax.Markers(validation, plot::kRed, plot::Marker::kDot, 3);
}

}  // namespace

void WriteLossCurves(const std::filesystem::path& png, const std::vector<nlohmann::json>& rows) {
  constexpr int kWidth = 900, kPanel = 380;
  plot::Figure fig(kWidth, 2 * kPanel + 30);
  fig.SetTitle("training: free energy = KL + NLL, per sequence");
  LossPanel(fig, {0, 30, kWidth, kPanel}, rows, "kl", "KL (posterior vs prior): the curve to watch");
  LossPanel(fig, {0, 30 + kPanel, kWidth, kPanel}, rows, "nll", "NLL (reconstruction)");
  fig.Save(png);
}

void WriteReconstructions(const std::filesystem::path& png, const torch::Tensor& frames,
                          const torch::Tensor& reconstructions, const torch::Tensor& predictions, int observed,
                          const ModelOptions& m) {
  const int64_t seqs = frames.size(0), steps = frames.size(1), s = m.image_size;
  const int scale = s < 96 ? 2 : 1, cell = int(s) * scale + 2;
  cv::Mat img(int(seqs) * (3 * cell + 8) + 20, int(steps) * cell + 90, CV_8UC3, cv::Scalar(255, 255, 255));
  const auto to_image = [&](const torch::Tensor& chw) {
    const auto u8 =
        (chw * m.pixel_std + m.pixel_mean).mul(255.0).clamp(0, 255).to(torch::kUInt8).permute({1, 2, 0}).contiguous();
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
      cv::putText(img, labels[r], {4, y + cell / 2}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1,
                  cv::LINE_AA);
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
