#include "latentslam/run_evaluation.h"

#include <opencv2/imgproc.hpp>

#include <fstream>
#include <sstream>

#include "latentslam/alignment.h"
#include "latentslam/atomic_file.h"
#include "latentslam/png_file.h"
#include "latentslam/errors.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

Json ReadJsonFile(const fs::path& p) {
  std::ifstream in(p);
  if (!in) throw DataError(p.string() + ": missing (not an lslam-run output folder?)");
  const Json j = Json::parse(in, nullptr, false);
  if (j.is_discarded()) throw DataError(p.string() + ": not valid JSON");
  return j;
}


}  // namespace

RunEvaluation EvaluateRun(const fs::path& dir, const FlightReader& flight, const EvalConfig& config) {
  RunEvaluation r;
  r.name = dir.filename().string();
  if (r.name.empty()) r.name = dir.parent_path().filename().string();
  const Json map = ReadJsonFile(dir / "map.json");
  r.summary = ReadJsonFile(dir / "summary.json");
  const FlightTracks& t = flight.tracks();
  if (!t.has_groundtruth()) throw DataError(flight.path().string() + ": /groundtruth/pose: missing; evaluation needs it");
  try {
    r.kind = map.at("view_cells").at("kind").get<std::string>();
    const Json& vc = map.at("parameters").at("view_cells");
    r.threshold = vc.at(r.kind == "latent" ? "latent_threshold" : "template_threshold").get<double>();
  } catch (const Json::exception& e) {
    throw DataError((dir / "map.json").string() + ": parameters.view_cells: " + e.what());
  }
  std::vector<FrameObservation> frames;
  std::vector<int> rows, experience;
  std::ifstream in(dir / "frames.jsonl");
  if (!in) throw DataError((dir / "frames.jsonl").string() + ": missing");
  int line_no = 0;
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    const Json j = Json::parse(line, nullptr, false);
    const std::string where = (dir / "frames.jsonl").string() + ": line " + std::to_string(line_no);
    if (j.is_discarded()) throw DataError(where + ": not valid JSON");
    const int64_t row = j.value("frame", int64_t(-1));
    if (row < 0 || size_t(row) >= flight.size()) {
      throw DataError(where + ": frame " + std::to_string(row) + " is not a frame of " + flight.path().string() +
                      " (" + std::to_string(flight.size()) + " frames): another flight?");
    }
    FrameObservation o;
    o.timestamp = t.timestamps[size_t(row)];
    o.groundtruth = {t.groundtruth(row, 0), t.groundtruth(row, 1), t.groundtruth(row, 3)};
    o.view_cell = j.value("view_cell", -1);
    o.new_cell = j.value("new_cell", false);
    o.best_cell = j.value("best_cell", -1);
    o.distance = j["distance"].is_number() ? j["distance"].get<double>() : 1e300;
    frames.push_back(o);
    rows.push_back(int(row));
    experience.push_back(j.value("experience", -1));
  }
  if (frames.size() < 2) throw DataError((dir / "frames.jsonl").string() + ": fewer than two frames");
  r.loops = EvaluateLoopClosures(frames, r.threshold, config);

  // Map error: each frame's experience, where the relaxed map finally put it.
  const Json& exps = map.at("experiences");
  std::vector<Eigen::Vector2d> mapped, odometry;
  for (size_t i = 0; i < frames.size(); ++i) {
    const int e = experience[i];
    if (e < 0 || size_t(e) >= exps.size()) throw DataError((dir / "frames.jsonl").string() + ": experience out of range");
    mapped.emplace_back(exps[size_t(e)].at("x").get<double>(), exps[size_t(e)].at("y").get<double>());
    r.groundtruth.emplace_back(frames[i].groundtruth.x, frames[i].groundtruth.y);
    odometry.emplace_back(t.odometry(rows[i], 0), t.odometry(rows[i], 1));
  }
  const Similarity2 to_gt = AlignSimilarity(mapped, r.groundtruth);
  const AlignmentError me = ResidualError(to_gt, mapped, r.groundtruth);
  const AlignmentError oe = ResidualError(AlignSimilarity(odometry, r.groundtruth), odometry, r.groundtruth);
  r.map_rms = me.rms, r.map_max = me.max, r.odometry_rms = oe.rms, r.odometry_max = oe.max;
  for (const auto& p : mapped) r.map_aligned.push_back(to_gt.Apply(p));
  return r;
}

Json RunEvaluation::ToJson() const {
  Json curve = Json::array();
  for (const auto& p : loops.curve) curve.push_back({p.threshold, p.precision, p.recall});
  return {{"name", name},
          {"view_cells", kind},
          {"threshold", threshold},
          {"frames", loops.frames},
          {"revisits", loops.revisits},
          {"matches", loops.matches},
          {"true_matches", loops.true_matches},
          {"false_matches", loops.false_matches},
          {"far_merges", loops.far_merges},
          {"local_matches", loops.local_matches},
          {"precision", loops.precision},
          {"recall", loops.recall},
          {"pr_auc", loops.pr_auc},
          {"map_error_m", {{"rms", map_rms}, {"max", map_max}}},
          {"odometry_error_m", {{"rms", odometry_rms}, {"max", odometry_max}}},
          {"counts", {{"view_cells", summary.value("view_cells", 0)}, {"experiences", summary.value("experiences", 0)},
                      {"links", summary.value("links", 0)}, {"loop_closures", summary.value("loop_closures", 0)}}},
          {"latency_ms", summary.value("latency_ms", Json::object())},
          {"pr_curve", curve}};
}

void WriteReport(const fs::path& out, const std::vector<RunEvaluation>& runs, const Json& context) {
  fs::create_directories(out);
  Json report = context;
  report["runs"] = Json::array();
  for (const auto& r : runs) report["runs"].push_back(r.ToJson());
  WriteFileAtomically(out / "report.json", report.dump(2) + "\n");

  std::ostringstream md;
  md.precision(3);
  md << "# lslam-eval report\n\n";
  for (auto it = context.begin(); it != context.end(); ++it) md << "- " << it.key() << ": " << it.value().dump() << "\n";
  md << "\n| run | view cells | threshold | precision | recall | PR-AUC | matches (true / false / far) | revisits |"
        " map RMS / max (m) | odometry RMS (m) | view cells made | loop closures | total ms p50 |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const Json lat = r.summary.value("latency_ms", Json::object());
    md << "| " << r.name << " | " << r.kind << " | " << r.threshold << " | " << r.loops.precision << " | "
       << r.loops.recall << " | " << r.loops.pr_auc << " | " << r.loops.true_matches << " / " << r.loops.false_matches
       << " / " << r.loops.far_merges << " | " << r.loops.revisits << " | " << r.map_rms << " / " << r.map_max << " | "
       << r.odometry_rms << " | " << r.summary.value("view_cells", 0) << " | " << r.summary.value("loop_closures", 0)
       << " | " << (lat.contains("total") ? lat["total"].value("p50", 0.0) : 0.0) << " |\n";
  }
  md << "\nPrecision and recall: docs/evaluation.md. The curves: pr_curves.png; maps over ground truth: map_<run>.png.\n";
  WriteFileAtomically(out / "report.md", md.str());

  // Precision-recall curves of every run.
  const int w = 640, h = 480, m = 50;
  cv::Mat pr(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  cv::rectangle(pr, {m, 20}, {w - 20, h - m}, cv::Scalar(0, 0, 0), 1);
  const auto px = [&](double recall, double precision) {
    return cv::Point(int(m + recall * (w - 20 - m)), int(h - m - precision * (h - m - 20)));
  };
  const cv::Scalar colors[] = {{200, 90, 30}, {40, 40, 210}, {40, 150, 40}, {150, 40, 150}};
  for (size_t k = 0; k < runs.size(); ++k) {
    const auto& c = runs[k].loops.curve;
    const cv::Scalar col = colors[k % 4];
    cv::Point last = px(0, 1);
    for (const auto& p : c) {
      const cv::Point q = px(p.recall, p.precision);
      cv::line(pr, last, q, col, 2, cv::LINE_AA);
      last = q;
    }
    cv::circle(pr, px(runs[k].loops.recall, runs[k].loops.precision), 5, col, 2);
    cv::putText(pr, cv::format("%s (%s): AUC %.3f", runs[k].name.c_str(), runs[k].kind.c_str(), runs[k].loops.pr_auc),
                {m + 10, 40 + 18 * int(k)}, cv::FONT_HERSHEY_SIMPLEX, 0.5, col, 1, cv::LINE_AA);
  }
  cv::putText(pr, "recall", {w / 2 - 20, h - 15}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(pr, "precision", {2, 14}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  cv::putText(pr, "circles: the run's own threshold", {m + 10, h - m - 10}, cv::FONT_HERSHEY_SIMPLEX, 0.45,
              cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  WritePngAtomically(out / "pr_curves.png", pr);

  // Each map, aligned, over the ground truth.
  for (const auto& r : runs) {
    Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
    for (const auto* pts : {&r.groundtruth, &r.map_aligned}) {
      for (const auto& p : *pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    const double scale = 560.0 / std::max(1.0, (hi - lo).maxCoeff());
    cv::Mat img(int((hi.y() - lo.y()) * scale) + 60, int((hi.x() - lo.x()) * scale) + 40, CV_8UC3, cv::Scalar(255, 255, 255));
    const auto q = [&](const Eigen::Vector2d& p) {
      return cv::Point(int(20 + (p.x() - lo.x()) * scale), int(40 + (hi.y() - p.y()) * scale));
    };
    for (size_t i = 1; i < r.groundtruth.size(); ++i) cv::line(img, q(r.groundtruth[i - 1]), q(r.groundtruth[i]), cv::Scalar(40, 150, 40), 2, cv::LINE_AA);
    for (size_t i = 1; i < r.map_aligned.size(); ++i) cv::line(img, q(r.map_aligned[i - 1]), q(r.map_aligned[i]), cv::Scalar(200, 90, 30), 1, cv::LINE_AA);
    cv::putText(img, cv::format("%s: ground truth (green), map aligned (blue), RMS %.2f m", r.name.c_str(), r.map_rms), {6, 18},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
    WritePngAtomically(out / ("map_" + r.name + ".png"), img);
  }
}

}  // namespace lslam
