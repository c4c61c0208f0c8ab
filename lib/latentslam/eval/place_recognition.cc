#include "latentslam/eval/place_recognition.h"

#include <algorithm>
#include <fstream>
#include <sstream>

#include "latentslam/io/frame_log.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/util/errors.h"

namespace lslam {
using Json = nlohmann::json;

Json PlaceRecognitionResult::ToJson() const {
  Json c = Json::array();
  for (const auto& p : curve) c.push_back({p.threshold, p.precision, p.recall});
  return {{"queries", queries},
          {"correct_at_1", correct_at_1},
          {"recall_at_1", recall_at_1},
          {"pr_auc", pr_auc},
          {"pr_curve", c}};
}

PlaceRecognitionResult ScorePlaceRecognition(const std::vector<int>& best, const std::vector<double>& distance,
                                             const std::vector<std::set<int>>& truth) {
  PlaceRecognitionResult r;
  r.queries = int(best.size());
  std::vector<std::pair<double, bool>> scored;
  for (size_t q = 0; q < best.size(); ++q) {
    const bool ok = q < truth.size() && truth[q].count(best[q]) > 0;
    r.correct_at_1 += ok;
    if (best[q] >= 0) scored.emplace_back(distance[q], ok);
  }
  r.recall_at_1 = r.queries > 0 ? double(r.correct_at_1) / r.queries : 0;
  r.pr_auc = PrecisionRecallCurve(std::move(scored), r.queries, r.curve);
  return r;
}

PlaceRecognitionResult EvaluatePlaceRecognition(const std::filesystem::path& reference_run,
                                                const std::filesystem::path& query_run,
                                                const std::filesystem::path& gt_csv) {
  CheckRunFolder(reference_run);
  CheckRunFolder(query_run);
  // Reference: which frame made each view cell.
  std::vector<int> frame_of_cell;
  for (const FrameLogRow& row : ReadFrameLog(reference_run / "frames.jsonl")) {
    if (row.new_cell) frame_of_cell.push_back(int(row.frame));
  }
  std::vector<int> best;
  std::vector<double> distance;
  for (const FrameLogRow& row : ReadFrameLog(query_run / "frames.jsonl")) {
    const int cell = row.best_cell;
    best.push_back(cell >= 0 && cell < int(frame_of_cell.size()) ? frame_of_cell[size_t(cell)] : -1);
    distance.push_back(row.distance);
  }
  std::ifstream in(gt_csv);
  if (!in) throw DataError(gt_csv.string() + ": cannot open ground truth");
  std::vector<std::set<int>> truth(best.size());
  std::string line;
  std::getline(in, line);  // header
  for (int n = 2; std::getline(in, line); ++n) {
    std::istringstream s(line);
    int q = -1;
    char comma = 0;
    if (!(s >> q >> comma) || comma != ',' || q < 0) {
      throw DataError(gt_csv.string() + ": line " + std::to_string(n) + ": expected query_index,reference indices");
    }
    if (size_t(q) >= truth.size()) continue;  // queries the run did not reach
    for (int ref = 0; s >> ref;) truth[size_t(q)].insert(ref);
  }
  return ScorePlaceRecognition(best, distance, truth);
}

}  // namespace lslam
