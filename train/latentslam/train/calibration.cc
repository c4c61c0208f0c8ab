#include "latentslam/train/calibration.h"

#include <spdlog/spdlog.h>

#include "latentslam/infer/posterior_filter.h"
#include "latentslam/source/flight_source.h"
#include "latentslam/train/export.h"

namespace lslam::train {
namespace {

// The posterior means and mean stds of every frame of a flight, with its stamps and ground truth.
CalibrationRecording Describe(infer::PosteriorFilter& filter, const std::string& flight) {
  const auto source = OpenFlightSource(flight);
  const bool commands = source->action_names() == filter.info().action_names;
  if (!commands) spdlog::warn("{}: not the model's commands: the posterior gets zero commands", flight);
  filter.Reset();
  CalibrationRecording r;
  r.name = flight;
  std::vector<std::vector<float>> rows;
  std::vector<float> prev;  // a_{t-1}
  bool groundtruth = true;
  Frame f;
  while (source->Next(f)) {
    const FrameView view{f.rgb.data, f.rgb.cols, f.rgb.rows, prev.empty() ? nullptr : prev.data(), int(prev.size())};
    const float* d = filter.Encode(view);
    rows.emplace_back(d, d + filter.size());
    const float* u = filter.uncertainty();
    float mean = 0;
    for (int k = 0; k < filter.size(); ++k) mean += u[k];
    r.uncertainty.push_back(mean / float(filter.size()));
    r.timestamps.push_back(f.timestamp);
    groundtruth = groundtruth && f.groundtruth && f.groundtruth->size() >= 4;
    if (groundtruth) r.groundtruth.push_back({(*f.groundtruth)[0], (*f.groundtruth)[1], (*f.groundtruth)[3]});
    prev = commands ? f.action : std::vector<float>();
  }
  if (!groundtruth) r.groundtruth.clear();
  r.descriptors.resize(Eigen::Index(rows.size()), filter.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    r.descriptors.row(Eigen::Index(i)) = Eigen::Map<const Eigen::RowVectorXf>(rows[i].data(), filter.size());
  }
  return r;
}

}  // namespace

ViewCellCalibration CalibrateModel(const std::filesystem::path& model, const std::vector<std::string>& flights,
                                   const CalibrationRule& rule, const EvalOptions& eval,
                                   const std::filesystem::path& out) {
  infer::PosteriorFilter filter(model.string());
  std::vector<CalibrationRecording> recordings;
  for (const std::string& f : flights) recordings.push_back(Describe(filter, f));
  const ViewCellCalibration c = CalibrateViewCells(recordings, rule, eval);
  ModelCalibration stamp;
  stamp.latent_threshold = c.latent_threshold;
  stamp.latent_max_uncertainty = c.latent_max_uncertainty;
  nlohmann::json rule_json = {{"refused_fraction", rule.refused_fraction},
                              {"min_precision", rule.min_precision},
                              {"match_radius_m", eval.match_radius_m},
                              {"match_heading_deg", eval.match_heading_deg},
                              {"exclude_recent_s", eval.exclude_recent_s}};
  if (rule.given_threshold) rule_json["given_threshold"] = *rule.given_threshold;
  if (rule.given_max_uncertainty) rule_json["given_max_uncertainty"] = *rule.given_max_uncertainty;
  stamp.evidence = {{"rule", rule_json},      {"flights", flights},       {"frames", c.frames}, {"scored", c.scored},
                    {"revisits", c.revisits}, {"precision", c.precision}, {"recall", c.recall}};
  // The curve at 20 thresholds spread over the scored matches (every point is in c.curve).
  nlohmann::json curve = nlohmann::json::array();
  for (size_t k = 0; k < 20 && !c.curve.empty(); ++k) {
    const PrPoint& p = c.curve[k * (c.curve.size() - 1) / 19];
    curve.push_back({p.threshold, p.precision, p.recall});
  }
  stamp.evidence["curve"] = curve;
  ExportWithCalibration(model, stamp, out);
  return c;
}

}  // namespace lslam::train
