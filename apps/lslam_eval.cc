// lslam-eval: loop-closure precision/recall and map error of lslam-run outputs vs ground truth.
#include <spdlog/spdlog.h>

#include <filesystem>
#include <string>
#include <vector>

#include "app.h"
#include "latentslam/eval/eval_options.h"
#include "latentslam/eval/place_recognition.h"
#include "latentslam/eval/report.h"
#include "latentslam/io/flight.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/errors.h"
#include "latentslam/util/progress.h"

namespace {

// The report's config.json, report.* and maps/ would land in a run folder (or another tool's) and
// break it: --out must be a folder of its own or a report's.
void CheckReportFolder(const std::string& out, const std::vector<std::string>& runs) {
  for (const auto& r : runs) {
    std::error_code ec;
    if (std::filesystem::equivalent(out, r, ec)) {
      throw lslam::ConfigError("--out " + out + ": is the --run folder " + r +
                               ": the report would overwrite the "
                               "run's config.json; choose another folder");
    }
  }
  if (std::filesystem::exists(out) && !std::filesystem::is_directory(out)) {
    throw lslam::ConfigError("--out " + out + ": not a folder (the report folder)");
  }
  if (std::filesystem::exists(std::filesystem::path(out) / "summary.json")) {
    throw lslam::ConfigError("--out " + out +
                             ": holds a summary.json (an lslam-run output folder?): the report "
                             "would overwrite its config.json; choose another folder");
  }
  if (std::filesystem::exists(std::filesystem::path(out) / "config.json") &&
      !std::filesystem::exists(std::filesystem::path(out) / "report.json")) {  // a killed run's, a training folder's
    throw lslam::ConfigError("--out " + out +
                             ": holds a config.json that is not a report's: the report would "
                             "overwrite it; choose another folder");
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Evaluate lslam-run outputs against a flight's ground truth.", "lslam-eval"};
  lslam::app::CommonFlags flags;
  lslam::app::AddCommonFlags(app, flags, 0);
  std::vector<std::string> runs;
  std::string flight_path, out;
  app.add_option("--run", runs, "lslam-run output folders (several: side-by-side report)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--flight", flight_path, "the flight the runs mapped (with ground truth)")->check(CLI::ExistingFile);
  app.add_option("--out", out, "report folder: report.json, report.md, pr_curves.png, maps/<run>.png");
  auto* pr = lslam::app::AddSubcommand(app, flags, "place-recognition",
                                       "score query-vs-reference matching (e.g. the corridor pair)");
  std::string ref_run, query_run, truth, pr_out;
  pr->add_option("--reference-run", ref_run, "lslam-run over the reference frames, threshold 0")
      ->required()
      ->check(CLI::ExistingDirectory);
  pr->add_option("--query-run", query_run,
                 "lslam-run over the queries with --load-map of the reference, every frame matched")
      ->required()
      ->check(CLI::ExistingDirectory);
  pr->add_option("--ground-truth", truth, "CSV: query_index, space-separated reference indices")
      ->required()
      ->check(CLI::ExistingFile);
  pr->add_option("--out", pr_out, "JSON file to write")->required();

  return lslam::app::Main(app, argc, argv, flags, [&] {
    if (*pr) {
      const auto r = lslam::EvaluatePlaceRecognition(ref_run, query_run, truth);
      spdlog::info("{} queries: recall@1 {:.3f} ({} correct), PR-AUC {:.3f}", r.queries, r.recall_at_1, r.correct_at_1,
                   r.pr_auc);
      lslam::WriteFileAtomically(pr_out, r.ToJson().dump(2) + "\n");
      return lslam::kExitOk;
    }
    const auto config = lslam::config::Load<lslam::EvalOptions>(flags.config, flags.sets);
    if (flight_path.empty()) throw lslam::ConfigError("--flight: required (the flight with ground truth)");
    const lslam::FlightReader flight(flight_path);
    if (!flight.tracks().has_groundtruth()) {
      throw lslam::DataError(flight_path + ": /groundtruth/pose: missing; evaluation needs it");
    }
    spdlog::info("{}", lslam::Summarize(flight));
    if (lslam::app::CheckOnly(flags, config)) return lslam::kExitOk;
    if (runs.empty()) throw lslam::ConfigError("--run: give at least one lslam-run output folder");
    if (out.empty()) throw lslam::ConfigError("--out: required (the report folder)");
    CheckReportFolder(out, runs);
    std::vector<lslam::MapEvaluation> results;
    lslam::ProgressLine progress("runs", int64_t(runs.size()));
    for (const auto& r : runs) {
      results.push_back(lslam::EvaluateMap(r, flight, config));
      const auto& e = results.back();
      spdlog::info(
          "{} ({}): precision {:.3f}, recall {:.3f} at threshold {}, PR-AUC {:.3f}, {} far merges; map RMS "
          "{:.2f} m (raw odometry {:.2f} m)",
          e.name, lslam::Name(e.kind), e.loops.precision, e.loops.recall, e.threshold, e.loops.pr_auc,
          e.loops.far_merges, e.map_rms, e.odometry_rms);
      progress.Update(int64_t(results.size()));
    }
    progress.Finish();
    lslam::WriteReport(out, results, {{"flight", flight_path}, {"config", lslam::config::ToJson(config)}},
                       lslam::config::ToJson(config));
    spdlog::info("report: {}/report.md, {}/pr_curves.png", out, out);
    return lslam::kExitOk;
  });
}
