#include "latentslam/eval/report.h"

#include <cstdio>
#include <sstream>

#include "latentslam/io/map_viewer.h"
#include "latentslam/io/run_manifest.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/plot.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

// `v` with `decimals` decimals, zeros kept ("0.000", not "0").
std::string Fixed(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}

std::vector<plot::Point> Points(const std::vector<Eigen::Vector2d>& v) {
  std::vector<plot::Point> out;
  for (const auto& p : v) out.push_back({p.x(), p.y()});
  return out;
}

// Every run's precision-recall curve, from its first real point (the curve has no point at
// recall 0), with the run's own threshold marked on it.
void WritePrCurves(const fs::path& png, const std::vector<MapEvaluation>& runs) {
  plot::Figure fig(720, 600);
  fig.SetTitle("Loop closures: precision vs recall over the match threshold");
  plot::Axes& ax = fig.AddAxes(plot::DataArea({0, 24, 720, 576}));
  // A little beyond 0..1 so that curves along precision 1 or recall 1 stay off the frame.
  ax.SetLimits(-0.02, 1.02, -0.02, 1.02).SetGrid(true).SetXLabel("recall").SetYLabel("precision");
  for (size_t k = 0; k < runs.size(); ++k) {
    const MapEvaluation& r = runs[k];
    std::vector<plot::Point> curve;
    for (const PrPoint& p : r.loops.curve) curve.push_back({p.recall, p.precision});
    ax.Line(curve, plot::Palette(k), 2, r.name + " (" + Name(r.kind) + "): PR-AUC " + Fixed(r.loops.pr_auc, 3));
    ax.Markers({{r.loops.recall, r.loops.precision}}, plot::Palette(k), plot::Marker::kCircle, 7);
  }
  ax.Markers({}, plot::kGray, plot::Marker::kCircle, 7, "each run's own threshold");
  fig.Save(png);
}

// One run's map, aligned, over the ground truth.
void WriteMapOverlay(const fs::path& png, const MapEvaluation& r) {
  plot::Figure fig(760, 680);
  fig.SetTitle(r.name + " (" + Name(r.kind) + " view cells): map aligned to ground truth, RMS " + Fixed(r.map_rms, 2) +
               " m, max " + Fixed(r.map_max, 2) + " m");
  plot::Axes& ax = fig.AddAxes(plot::DataArea({0, 24, 760, 656}));
  ax.SetEqualAspect(true).SetXLabel("x (m)").SetYLabel("y (m)");
  ax.Line(Points(r.groundtruth), plot::kGreen, 3, "ground truth");
  ax.Line(Points(r.map_aligned), plot::kBlue, 1, "map (aligned)");
  if (!r.groundtruth.empty())
    ax.Markers(Points({r.groundtruth.front()}), plot::kBlack, plot::Marker::kSquare, 6, "start");
  fig.Save(png);
}

// The same run as a page (io/map_viewer.h): the tracks over the ground truth, the frame slider on
// the aligned map, and each accepted closure marked with its verdict.
MapViewerData EvaluationViewerData(const MapEvaluation& r) {
  MapViewerData d;
  d.title = r.name + " (" + Name(r.kind) + " view cells): map aligned to ground truth";
  d.note = "RMS " + Fixed(r.map_rms, 2) + " m, dead reckoning " + Fixed(r.dead_reckoning_rms, 2) + " m; closures " +
           std::to_string(r.true_closures) + " true (purple ring), " + std::to_string(r.false_closures) +
           " false (red), " + std::to_string(r.unclear_closures) + " unclear (orange)";
  d.tracks.push_back({"ground truth", "#2e7d32", true, r.groundtruth, {}});
  d.tracks.push_back({"dead reckoning (aligned)", "#ef6c00", true, r.dead_reckoning_aligned, {}});
  d.tracks.push_back({"map (aligned)", "#1565c0", true, r.map_aligned, {}});
  d.platform = r.map_aligned;
  for (const ClosureCheck& c : r.closures) {
    if (c.frame < 0 || size_t(c.frame) >= d.platform.size()) continue;
    const std::string color = c.verdict == ClosureVerdict::kTrue    ? "#8e24aa"
                              : c.verdict == ClosureVerdict::kFalse ? "#d50000"
                                                                    : "#ff9800";
    d.marks.push_back({size_t(c.frame), color,
                       std::string(Name(c.verdict)) + " closure at experience " + std::to_string(c.experience)});
  }
  return d;
}

}  // namespace

void WriteReport(const fs::path& out, const std::vector<MapEvaluation>& evaluated, const Json& context,
                 const Json& config) {
  // A run is named by its folder: two runs in folders of one name (a/out, b/out) are told apart
  // as "out" and "out (2)", in the tables and in maps/.
  std::vector<MapEvaluation> runs = evaluated;
  for (size_t i = 0; i < runs.size(); ++i) {
    int same = 1;
    for (size_t j = 0; j < i; ++j) same += evaluated[j].name == evaluated[i].name ? 1 : 0;
    if (same > 1) runs[i].name += " (" + std::to_string(same) + ")";
  }
  // All or nothing: every file is staged, then renamed into place together (io/run_manifest.h).
  StagedOutputs staged(out);
  Json report = context;
  report["runs"] = Json::array();
  for (const auto& r : runs) report["runs"].push_back(r.ToJson());
  staged.Write("report.json", report.dump(2) + "\n");

  std::ostringstream md;
  md.precision(3);
  md << "# lslam-eval report\n\n";
  for (auto it = context.begin(); it != context.end(); ++it)
    md << "- " << it.key() << ": " << it.value().dump() << "\n";
  md << "\n| run | view cells | threshold | precision | recall | PR-AUC | matches (true / false / far) | revisits |"
        " map RMS / max (m) | map RMS / dead reckoning | accepted closures (true / false / unclear) |"
        " view cells made | frames without view | total ms p50 |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const Json lat = r.summary.value("latency_ms", Json::object());
    md << "| " << r.name << (r.false_closures > 0 ? " **(false loop closure)**" : "") << " | " << Name(r.kind) << " | "
       << r.threshold << " | " << r.loops.precision << " | " << r.loops.recall << " | " << r.loops.pr_auc << " | "
       << r.loops.true_matches << " / " << r.loops.false_matches << " / " << r.loops.far_merges << " | "
       << r.loops.revisits << " | " << r.map_rms << " / " << r.map_max << " | "
       << (r.RatioToDeadReckoning() ? Fixed(*r.RatioToDeadReckoning(), 3) : "-") << " | " << r.true_closures << " / "
       << r.false_closures << " / " << r.unclear_closures << " | " << r.summary.value("view_cells", Json(0)) << " | "
       << r.frames_without_view << " of " << r.loops.frames << " ("
       << Fixed(r.loops.frames > 0 ? 100.0 * r.frames_without_view / r.loops.frames : 0.0, 1) << " %) | "
       << (lat.contains("total") ? lat["total"].value("p50", 0.0) : 0.0) << " |\n";
  }
  if (!runs.empty()) {
    const MapEvaluation& r = runs.front();
    md << "| dead reckoning (" << r.name << "'s odometry, resets bridged, no loop closures) | | | | | | | | "
       << r.dead_reckoning_rms << " / " << r.dead_reckoning_max << " | 1 | | | | |\n"
       << "| raw odometry (with its resets) | | | | | | | | " << r.odometry_rms << " / " << r.odometry_max
       << " | | | | | |\n";
  }
  md << "\n| run | map RMS (m) | shape RMS: map / dead reckoning (m, similarity) | nodes | node RMS / max (m) |"
        " node RMS / map RMS | offset from its experience p50 / p95 / max (m) |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    md << "| " << r.name << " | " << r.map_rms << " | " << r.map_shape_rms << " / " << r.dead_reckoning_shape_rms
       << " | " << r.nodes << " | " << r.node_rms << " / " << r.node_max << " | "
       << (r.map_rms > 0 ? Fixed(r.node_rms / r.map_rms, 2) : "-") << " | " << r.offset_p50 << " / " << r.offset_p95
       << " / " << r.offset_max << " |\n";
  }
  for (const auto& r : runs) {
    if (r.false_closures == 0) continue;
    md << "\n**" << r.name << " accepted " << r.false_closures << " false loop closure(s)** (ground truth more than "
       << context.value("config", Json::object()).value("far_merge_m", 2.0) << " m apart), at frames";
    for (const auto& c : r.closures) {
      if (c.verdict == ClosureVerdict::kFalse) md << " " << c.frame << " (" << c.groundtruth_distance_m << " m)";
    }
    md << ".\n";
  }
  md << "\nPrecision and recall: docs/evaluation.md. The curves: pr_curves.png; maps over ground truth: "
        "maps/<run>.png, "
        "and interactive: maps/<run>.html.\n";
  staged.Write("report.md", md.str());
  staged.Write("config.json", config.dump(2) + "\n");  // as config::WriteResolved writes it
  WritePrCurves(staged.Stage("pr_curves.png"), runs);
  for (const auto& r : runs) {
    WriteMapOverlay(staged.Stage("maps/" + r.name + ".png"), r);
    staged.Write("maps/" + r.name + ".html", MapViewerPage(EvaluationViewerData(r)));
  }
  staged.Commit();
}

}  // namespace lslam
