#include "latentslam/eval/loop_closure_metrics.h"

#include <gtest/gtest.h>

#include <functional>

namespace lslam {
namespace {

// A straight corridor flown twice, 1 m per second, 20 places; the second lap at t >= 100 s.
// `second_lap_cell(k)` says which cell the runtime matched at place k of the second lap.
std::vector<FrameObservation> TwoLaps(const std::function<int(int)>& second_lap_cell, double distance = 0.01) {
  std::vector<FrameObservation> f;
  for (int k = 0; k < 20; ++k) {  // first lap: a new cell per place
    FrameObservation o;
    o.logged.timestamp = k;
    o.groundtruth = {double(k), 0, 0};
    o.logged.view_cell = k;
    o.logged.new_cell = true;
    o.logged.best_cell = k > 0 ? k - 1 : -1;
    o.logged.distance = 0.5;
    f.push_back(o);
  }
  for (int k = 0; k < 20; ++k) {
    FrameObservation o;
    o.logged.timestamp = 100 + k;
    o.groundtruth = {double(k) + 0.1, 0.2, 0.1};
    o.logged.best_cell = second_lap_cell(k);
    o.logged.view_cell = o.logged.best_cell;
    o.logged.distance = distance;
    f.push_back(o);
  }
  return f;
}

TEST(LoopClosureMetricsTest, PerfectRecognitionHasPrecisionAndRecallOne) {
  const auto m = EvaluateLoopClosures(TwoLaps([](int k) { return k; }), 0.1, EvalOptions{});
  EXPECT_EQ(m.revisits, 20);
  EXPECT_EQ(m.matches, 20);
  EXPECT_EQ(m.true_matches, 20);
  EXPECT_EQ(m.false_matches, 0);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 1.0);
  EXPECT_NEAR(m.pr_auc, 1.0, 1e-12);
  // Local matches (cells made less than 10 s before) are neither true nor false.
  EXPECT_EQ(m.local_matches, 0);
}

// A query window scores only its frames: the second lap's places 10-19 (t 110-119 s), one of
// them (15) matched falsely; the places of the first lap still count as revisited.
TEST(LoopClosureMetricsTest, AQueryWindowScoresOnlyItsFrames) {
  EvalOptions o;
  o.queries_from_s = 110;
  o.queries_to_s = 119.5;
  const auto m = EvaluateLoopClosures(TwoLaps([](int k) { return k == 15 ? 3 : k; }), 0.1, o);
  EXPECT_EQ(m.revisits, 10);
  EXPECT_EQ(m.matches, 10);
  EXPECT_EQ(m.true_matches, 9);
  EXPECT_EQ(m.false_matches, 1);
  o.queries_from_s = 0;
  o.queries_to_s = 110;  // the first lap and places 0-9 of the second: 15 is not a query
  const auto before = EvaluateLoopClosures(TwoLaps([](int k) { return k == 15 ? 3 : k; }), 0.1, o);
  EXPECT_EQ(before.revisits, 10);
  EXPECT_EQ(before.false_matches, 0);
}

TEST(LoopClosureMetricsTest, OneFalseMergeLowersPrecisionAndIsAFarMerge) {
  // Place 15 of the second lap is taken for place 3: 12 m away.
  const auto m = EvaluateLoopClosures(TwoLaps([](int k) { return k == 15 ? 3 : k; }), 0.1, EvalOptions{});
  EXPECT_EQ(m.true_matches, 19);
  EXPECT_EQ(m.false_matches, 1);
  EXPECT_EQ(m.far_merges, 1);
  EXPECT_DOUBLE_EQ(m.precision, 19.0 / 20.0);
  EXPECT_DOUBLE_EQ(m.recall, 19.0 / 20.0);
}

TEST(LoopClosureMetricsTest, ThresholdSweepGivesTheCurve) {
  // Second lap distances 0.01 ... 0.20; place 5 (distance 0.06) is matched falsely.
  std::vector<FrameObservation> f = TwoLaps([](int k) { return k == 5 ? 12 : k; });
  for (int k = 0; k < 20; ++k) f[size_t(20 + k)].logged.distance = 0.01 * (k + 1);
  // At the run's threshold 0.045 (4 matches, all true) precision is 1 and recall 4/20.
  const auto m = EvaluateLoopClosures(f, 0.045, EvalOptions{});
  EXPECT_EQ(m.matches, 4);
  EXPECT_DOUBLE_EQ(m.precision, 1.0);
  EXPECT_DOUBLE_EQ(m.recall, 0.2);
  ASSERT_EQ(m.curve.size(), 20u);
  EXPECT_DOUBLE_EQ(m.curve[4].precision, 1.0);        // threshold 0.05
  EXPECT_DOUBLE_EQ(m.curve[5].precision, 5.0 / 6.0);  // 0.06: the false one comes in
  EXPECT_DOUBLE_EQ(m.curve.back().recall, 19.0 / 20.0);
  EXPECT_GT(m.pr_auc, 0.85);
  EXPECT_LT(m.pr_auc, 0.95);
}

TEST(LoopClosureMetricsTest, OppositeHeadingIsNotTheSamePlace) {
  std::vector<FrameObservation> f = TwoLaps([](int k) { return k; });
  for (int k = 0; k < 20; ++k) f[size_t(20 + k)].groundtruth.yaw = 3.1;  // flown the other way
  const auto m = EvaluateLoopClosures(f, 0.1, EvalOptions{});
  EXPECT_EQ(m.revisits, 0);
  EXPECT_EQ(m.true_matches, 0);
  EXPECT_EQ(m.false_matches, 20);
  EXPECT_EQ(m.far_merges, 0);  // false, but the same spot: not a merge of far places
}

// A run that continued a loaded map of 5 cells: its own cells are 5, 6, ...; a frame matched onto
// a loaded cell (where it was made is not known) is counted apart and not scored.
TEST(LoopClosureMetricsTest, MatchesOntoALoadedMapAreCountedApart) {
  auto f = TwoLaps([](int k) { return k + 5; });
  for (auto& o : f) {
    if (o.logged.new_cell) o.logged.view_cell += 5;
    if (o.logged.new_cell && o.logged.best_cell >= 0) o.logged.best_cell += 5;
  }
  f[0].logged.best_cell = 3;  // the first frame's nearest cell is one of the loaded map's
  f[0].logged.distance = 0.01;
  f[25].logged.best_cell = 1;
  const auto m = EvaluateLoopClosures(f, 0.1, EvalOptions{}, 5);
  EXPECT_EQ(m.loaded_map_matches, 2);
  EXPECT_EQ(m.matches, 19);
  EXPECT_EQ(m.true_matches, 19);
  EXPECT_EQ(m.revisits, 20) << "revisits are of this run's own frames";
  EXPECT_THROW(EvaluateLoopClosures(f, 0.1, EvalOptions{}), std::invalid_argument)
      << "cells from 5 without a loaded map";
}

}  // namespace
}  // namespace lslam
