// Place recognition between two traversals (the real corridor benchmark, Milford 2013): every
// query frame's nearest reference frame and distance, scored against the ground-truth matches.
// The frames come from two lslam-run outputs: the reference run with every frame its own view
// cell (threshold 0), the query run continuing from its map with every frame matched
// (threshold at the maximum), so each query's best_cell is its nearest reference frame.
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "latentslam/eval/loop_closure_metrics.h"

namespace lslam {

struct PlaceRecognitionResult {
  int queries = 0;
  int correct_at_1 = 0;
  double recall_at_1 = 0;
  std::vector<PrPoint> curve;  // accept a query's best match when its distance <= threshold
  double pr_auc = 0;
  nlohmann::json ToJson() const;
};

// best_reference[q] (-1: none) with distance[q]; truth[q] the reference frames that show query q.
PlaceRecognitionResult ScorePlaceRecognition(const std::vector<int>& best_reference,
                                             const std::vector<double>& distance,
                                             const std::vector<std::set<int>>& truth);

// Reads the two runs' frames.jsonl and the ground-truth CSV (query_index, space-separated
// reference indices). Throws DataError naming the file and line.
PlaceRecognitionResult EvaluatePlaceRecognition(const std::filesystem::path& reference_run,
                                                const std::filesystem::path& query_run,
                                                const std::filesystem::path& ground_truth_csv);

}  // namespace lslam
