#include "latentslam/eval/report.h"

#include <opencv2/imgproc.hpp>

#include <sstream>

#include "latentslam/util/atomic_file.h"
#include "latentslam/util/png_file.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

void WriteReport(const fs::path& out, const std::vector<MapEvaluation>& runs, const Json& context) {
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
        " map RMS / max (m) | map RMS / dead reckoning | accepted closures (true / false / unclear) |"
        " view cells made | total ms p50 |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const Json lat = r.summary.value("latency_ms", Json::object());
    md << "| " << r.name << (r.false_closures > 0 ? " **(false loop closure)**" : "") << " | " << r.kind << " | "
       << r.threshold << " | " << r.loops.precision << " | " << r.loops.recall << " | " << r.loops.pr_auc << " | "
       << r.loops.true_matches << " / " << r.loops.false_matches << " / " << r.loops.far_merges << " | "
       << r.loops.revisits << " | " << r.map_rms << " / " << r.map_max << " | "
       << (r.dead_reckoning_rms > 0 ? r.map_rms / r.dead_reckoning_rms : 0.0) << " | " << r.true_closures << " / "
       << r.false_closures << " / " << r.unclear_closures << " | " << r.summary.value("view_cells", 0) << " | "
       << (lat.contains("total") ? lat["total"].value("p50", 0.0) : 0.0) << " |\n";
  }
  if (!runs.empty()) {
    const MapEvaluation& r = runs.front();
    md << "| dead reckoning (" << r.name << "'s odometry, resets bridged, no loop closures) | | | | | | | | "
       << r.dead_reckoning_rms << " / " << r.dead_reckoning_max << " | 1 | | | |\n"
       << "| raw odometry (with its resets) | | | | | | | | " << r.odometry_rms << " / " << r.odometry_max
       << " | | | | |\n";
  }
  for (const auto& r : runs) {
    if (r.false_closures == 0) continue;
    md << "\n**" << r.name << " accepted " << r.false_closures << " false loop closure(s)** (ground truth more than "
       << context.value("config", Json::object()).value("far_merge_m", 2.0) << " m apart), at frames";
    for (const auto& c : r.closures) {
      if (c.verdict == "false") md << " " << c.frame << " (" << c.groundtruth_distance_m << " m)";
    }
    md << ".\n";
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
