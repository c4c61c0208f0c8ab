#include "latentslam/train/training_plots.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "flight_fixtures.h"

namespace lslam::train {
namespace {

cv::Mat Read(const std::filesystem::path& png) { return cv::imread(png.string(), cv::IMREAD_COLOR); }

// Pixels of `img` that are strongly red (the validation curves).
int RedPixels(const cv::Mat& img) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      n += p[2] > 180 && p[1] < 90 && p[0] < 90;
    }
  }
  return n;
}

TEST(TrainingPlotsTest, LossCurvesDrawKlAndNllForTrainAndValidation) {
  const auto dir = lslam::testing::TestDir("training-plots-loss");
  std::vector<nlohmann::json> rows = {
      {{"step", 0}, {"val_free_energy", 41170.0}, {"val_kl", 3.0}, {"val_nll", 41167.0}}};
  for (int s = 10; s <= 300; s += 10) {
    rows.push_back(
        {{"step", s}, {"free_energy", 40000.0 / s + 50}, {"kl", 20.0 - 10.0 / s}, {"nll", 40000.0 / s + 30}});
    if (s % 100 == 0) rows.push_back({{"step", s}, {"val_free_energy", 1.0}, {"val_kl", 19.0}, {"val_nll", 400.0 / s}});
  }
  WriteLossCurves(dir / "loss.png", rows);
  const cv::Mat img = Read(dir / "loss.png");
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 900);
  EXPECT_GT(img.rows, 600);
  // Validation curves and dots in red, in the KL (top) and the NLL (bottom) panel.
  EXPECT_GT(RedPixels(img.rowRange(0, img.rows / 2)), 50);
  EXPECT_GT(RedPixels(img.rowRange(img.rows / 2, img.rows)), 50);
}

TEST(TrainingPlotsTest, ReconstructionsShowThreeRowsPerSequence) {
  const auto dir = lslam::testing::TestDir("training-plots-recon");
  ModelOptions m;
  m.image_size = 32;
  const auto frames = torch::zeros({2, 5, 3, 32, 32});
  WriteReconstructions(dir / "recon.png", frames, frames + 1, frames - 1, 2, m);
  const cv::Mat img = Read(dir / "recon.png");
  ASSERT_FALSE(img.empty());
  const int cell = 32 * 2 + 2;  // frames under 96 px are shown 2x
  EXPECT_EQ(img.cols, 5 * cell + 90);
  EXPECT_EQ(img.rows, 2 * (3 * cell + 8) + 20);
}

}  // namespace
}  // namespace lslam::train
