// The calibration rule (lib/latentslam/eval/view_cell_calibration.h) on recordings built with
// known answers: two laps of 20 places 1 m apart, the second lap 100 s after the first.
#include "latentslam/eval/view_cell_calibration.h"

#include <gtest/gtest.h>

#include <random>

#include "latentslam/util/errors.h"

namespace lslam {
namespace {

// A model's descriptors: place k's own direction plus noise of `noise` sd per dimension, plus
// `offset` along one direction shared by every place (a model that spends most of its
// descriptor on what every frame has in common, which crowds all cosine distances towards 0).
CalibrationRecording TwoLaps(double noise, double offset) {
  std::mt19937 rng(7);
  std::normal_distribution<float> n01(0, 1);
  constexpr int kPlaces = 20, kDim = 32;
  Eigen::MatrixXf places(kPlaces, kDim);
  for (int k = 0; k < kPlaces; ++k) {
    for (int d = 0; d < kDim; ++d) places(k, d) = n01(rng);
    places.row(k).normalize();
  }
  CalibrationRecording r;
  r.name = "two laps";
  r.descriptors.resize(2 * kPlaces, kDim);
  for (int lap = 0; lap < 2; ++lap) {
    for (int k = 0; k < kPlaces; ++k) {
      const int i = lap * kPlaces + k;
      for (int d = 0; d < kDim; ++d)
        r.descriptors(i, d) = places(k, d) + float(noise) * n01(rng) + (d == 0 ? float(offset) : 0.f);
      r.uncertainty.push_back(0.01f * float(i + 1));
      r.timestamps.push_back(100.0 * lap + k);
      r.groundtruth.push_back({double(k), 0, 0});
    }
  }
  return r;
}

CalibrationRule NothingRefused() {
  CalibrationRule rule;
  rule.refused_fraction = 0;
  return rule;
}

// Lap 2 matches its own places (20 revisits, true), lap 1's frames after 10 s only other places
// (10 false, at a cosine distance near 1): the threshold is the largest true distance, where
// precision is 1 and recall 1; the false matches are all beyond it.
TEST(ViewCellCalibrationTest, TheThresholdKeepsEveryTrueMatchAndNoFalseOne) {
  const ViewCellCalibration c = CalibrateViewCells({TwoLaps(0.05, 0)}, NothingRefused(), EvalOptions{});
  EXPECT_EQ(c.frames, 40);
  EXPECT_EQ(c.revisits, 20);
  EXPECT_EQ(c.scored, 30);
  EXPECT_DOUBLE_EQ(c.precision, 1.0);
  EXPECT_DOUBLE_EQ(c.recall, 1.0);
  EXPECT_GT(c.latent_threshold, 0);
  EXPECT_LT(c.latent_threshold, 0.5) << "the other places are near distance 1";
}

// Issue 27's test: two models whose descriptors spread differently each get their own threshold,
// and each keeps its precision. The shared offset (3x a place's own direction) crowds every
// cosine distance by about 1 / (1 + 3^2), so the second threshold is far below the first.
TEST(ViewCellCalibrationTest, ModelsWithOtherDescriptorScalesGetTheirOwnThresholds) {
  const ViewCellCalibration spread = CalibrateViewCells({TwoLaps(0.05, 0)}, NothingRefused(), EvalOptions{});
  const ViewCellCalibration crowded = CalibrateViewCells({TwoLaps(0.05, 3)}, NothingRefused(), EvalOptions{});
  EXPECT_LT(crowded.latent_threshold, 0.5 * spread.latent_threshold);
  EXPECT_DOUBLE_EQ(crowded.precision, 1.0);
  EXPECT_DOUBLE_EQ(crowded.recall, 1.0);
}

// 40 frames with uncertainties 0.01 ... 0.40: refusing 5 % keeps the 38 lowest (ceil(0.95 * 40)),
// so the limit is the 38th, 0.38; frames above it match nothing and count for nothing.
TEST(ViewCellCalibrationTest, TheUncertaintyLimitRefusesTheLeastCertainFraction) {
  CalibrationRule rule;
  rule.refused_fraction = 0.05;
  const ViewCellCalibration c = CalibrateViewCells({TwoLaps(0.05, 0)}, rule, EvalOptions{});
  EXPECT_FLOAT_EQ(float(c.latent_max_uncertainty), 0.38f);
  EXPECT_EQ(c.scored, 28) << "lap 2's last two frames are no view";
  EXPECT_EQ(c.revisits, 20) << "still places the run could have recognised";
}

// A second, short recording the model is far less sure of (real video beside synthetic flights:
// 4 frames at 0.51 ... 0.54, no ground truth). One quantile over all 44 frames keeps
// ceil(0.95 x 44) = 42 and so refuses 2 of its 4; each recording's own quantile keeps all 4
// (ceil(0.95 x 4) = 4), and the first recording's frames all lie below that limit.
TEST(ViewCellCalibrationTest, TheUncertaintyLimitKeepsMostOfEveryRecording) {
  CalibrationRecording unsure = TwoLaps(0.05, 0);
  unsure.name = "unsure";
  unsure.descriptors.conservativeResize(4, Eigen::NoChange);
  unsure.timestamps.resize(4);
  unsure.groundtruth.clear();
  unsure.uncertainty = {0.51f, 0.52f, 0.53f, 0.54f};
  CalibrationRule rule;
  rule.refused_fraction = 0.05;
  const ViewCellCalibration c = CalibrateViewCells({TwoLaps(0.05, 0), unsure}, rule, EvalOptions{});
  EXPECT_FLOAT_EQ(float(c.latent_max_uncertainty), 0.54f) << "the unsure recording's last frame";
  EXPECT_EQ(c.frames, 44);
  EXPECT_EQ(c.scored, 30) << "none of the first recording's frames is refused";
}

// Given values are kept as given and measured on the recordings: at the widest threshold (2, the
// largest cosine distance) every scored match is accepted, 20 true of 30; with the limit between
// lap 1's uncertainties (0.01 ... 0.20) and lap 2's (0.21 ... 0.40), lap 2 is no view, and only
// lap 1's 10 false matches are scored.
TEST(ViewCellCalibrationTest, GivenValuesAreKeptAndMeasured) {
  CalibrationRule rule = NothingRefused();
  rule.given_threshold = 2.0;
  rule.given_max_uncertainty = 0.405;
  const ViewCellCalibration all = CalibrateViewCells({TwoLaps(0.05, 0)}, rule, EvalOptions{});
  EXPECT_DOUBLE_EQ(all.latent_threshold, 2.0);
  EXPECT_DOUBLE_EQ(all.latent_max_uncertainty, 0.405);
  EXPECT_EQ(all.scored, 30);
  EXPECT_DOUBLE_EQ(all.precision, 20.0 / 30.0);
  EXPECT_DOUBLE_EQ(all.recall, 1.0);

  rule.given_max_uncertainty = 0.205;
  const ViewCellCalibration lap1 = CalibrateViewCells({TwoLaps(0.05, 0)}, rule, EvalOptions{});
  EXPECT_DOUBLE_EQ(lap1.latent_max_uncertainty, 0.205);
  EXPECT_EQ(lap1.scored, 10);
  EXPECT_EQ(lap1.revisits, 20);
  EXPECT_DOUBLE_EQ(lap1.recall, 0.0);

  rule.given_threshold = 0.0;  // below every distance: nothing matches
  const ViewCellCalibration none = CalibrateViewCells({TwoLaps(0.05, 0)}, rule, EvalOptions{});
  EXPECT_DOUBLE_EQ(none.latent_threshold, 0.0);
  EXPECT_DOUBLE_EQ(none.recall, 0.0);
}

TEST(ViewCellCalibrationTest, WithoutGroundTruthThereIsNoThreshold) {
  CalibrationRecording r = TwoLaps(0.05, 0);
  r.groundtruth.clear();
  EXPECT_THROW(CalibrateViewCells({r}, NothingRefused(), EvalOptions{}), DataError);
  r.timestamps.pop_back();
  EXPECT_THROW(CalibrateViewCells({r}, NothingRefused(), EvalOptions{}), std::invalid_argument);
}

}  // namespace
}  // namespace lslam
