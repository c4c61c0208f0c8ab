#include "latentslam/io/map_output.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

#include "latentslam/util/alignment.h"
#include "latentslam/io/map_file.h"
#include "latentslam/util/atomic_file.h"
#include "latentslam/util/png_file.h"

namespace lslam {
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

Json Percentiles(std::vector<double> v) {
  if (v.empty()) return Json::object();
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) { return v[std::min(v.size() - 1, size_t(q * double(v.size() - 1) + 0.5))]; };
  return {{"p50", at(0.5)}, {"p95", at(0.95)}, {"max", v.back()}};
}

// One panel of the figure: a track (and optionally the map's links) fitted into a square.
void DrawPanel(cv::Mat& img, cv::Rect box, const std::string& title, const std::vector<Eigen::Vector2d>& track,
               const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>>& links,
               const std::vector<Eigen::Vector2d>& nodes, cv::Scalar color) {
  cv::rectangle(img, box, cv::Scalar(180, 180, 180), 1);
  cv::putText(img, title, {box.x + 6, box.y + 18}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto* pts : {&track, &nodes}) {
    for (const auto& p : *pts) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  if (lo.x() > hi.x()) return;
  const double span = std::max(1.0, (hi - lo).maxCoeff());
  const double scale = (std::min(box.width, box.height - 30) - 20) / span;
  const Eigen::Vector2d mid = 0.5 * (lo + hi);
  const auto px = [&](const Eigen::Vector2d& p) {
    return cv::Point(int(box.x + box.width / 2 + (p.x() - mid.x()) * scale),
                     int(box.y + 15 + box.height / 2 - (p.y() - mid.y()) * scale));
  };
  for (const auto& [a, b] : links) cv::line(img, px(a), px(b), cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
  for (size_t i = 1; i < track.size(); ++i) {
    if ((track[i] - track[i - 1]).norm() * scale < 40) cv::line(img, px(track[i - 1]), px(track[i]), color, 1, cv::LINE_AA);
  }
  for (const auto& n : nodes) cv::circle(img, px(n), 2, color, cv::FILLED);
  // A 1 m scale bar.
  const cv::Point s0(box.x + 10, box.y + box.height - 12);
  cv::line(img, s0, s0 + cv::Point(int(scale), 0), cv::Scalar(0, 0, 0), 2);
  cv::putText(img, "1 m", s0 + cv::Point(int(scale) + 5, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
}

}  // namespace

MapOutput::MapOutput(const fs::path& dir, Json parameters)
    : dir_((fs::create_directories(dir), dir)),
      parameters_(std::move(parameters)),
      frames_(dir / "frames.jsonl"),
      trajectory_(dir / "trajectory.csv") {}

void MapOutput::Add(const FrameRecord& f, const FrameResult& r) {
  frames_.Add(f.index, f.timestamp, r);
  trajectory_.Add(f.index, f.timestamp, r, f.odometry, f.groundtruth);
  map_.emplace_back(r.map_pose.x, r.map_pose.y);
  if (f.odometry) odometry_.emplace_back((*f.odometry)[0], (*f.odometry)[1]);
  if (f.groundtruth) gt_.emplace_back((*f.groundtruth)[0], (*f.groundtruth)[1]);
  experience_of_frame_.push_back(r.experience.experience);
  offset_of_frame_.push_back(r.offset);
  ms_view_.push_back(r.ms_view);
  ms_pose_.push_back(r.ms_pose_cells);
  ms_map_.push_back(r.ms_experience);
  ms_total_.push_back(r.ms_total);
  loop_closures_ += r.experience.loop_closure;
  bridged_ += r.odometry.bridged;
  resets_ += r.odometry.reset;
}

Json MapOutput::Finish(const SlamRuntime& rt, const Json& extra_summary) {
  const ExperienceMap& em = rt.experience_map();
  const ViewCells& vc = rt.view_cells();
  WriteMapFile(dir_ / "map.json", rt.Snapshot(), parameters_);

  // summary.json
  Json summary = extra_summary;
  summary["frames"] = map_.size();
  summary["view_cells"] = vc.size();
  summary["experiences"] = em.experiences().size();
  summary["links"] = em.links().size();
  summary["loop_closures"] = loop_closures_;
  summary["odometry_bridged_frames"] = bridged_;
  summary["odometry_resets"] = resets_;
  summary["latency_ms"] = {{"view_cells", Percentiles(ms_view_)}, {"pose_cells", Percentiles(ms_pose_)},
                           {"experience_map", Percentiles(ms_map_)}, {"total", Percentiles(ms_total_)}};
  // Map error after the best similarity alignment, when ground truth is known. The map's
  // positions are the final (relaxed) poses of each frame's experience plus the odometry since it.
  std::vector<Eigen::Vector2d> final_map;
  for (size_t i = 0; i < experience_of_frame_.size(); ++i) {
    const Pose2& o = offset_of_frame_[i];
    const Pose2 p = Apply(em.experiences()[size_t(experience_of_frame_[i])].pose, Motion{o.x, o.y, o.yaw});
    final_map.emplace_back(p.x, p.y);
  }
  Similarity2 to_gt;
  const bool aligned = gt_.size() == final_map.size() && gt_.size() >= 2;
  if (aligned) {
    to_gt = AlignSimilarity(final_map, gt_);
    const AlignmentError e = ResidualError(to_gt, final_map, gt_);
    summary["map_error_m"] = {{"rms", e.rms}, {"max", e.max}};
    if (odometry_.size() == gt_.size()) {
      const AlignmentError o = ResidualError(AlignSimilarity(odometry_, gt_), odometry_, gt_);
      summary["odometry_error_m"] = {{"rms", o.rms}, {"max", o.max}};
    }
  }
  WriteFileAtomically(dir_ / "summary.json", summary.dump(2) + "\n");

  // map.png: ground truth | raw odometry | experience map (aligned to ground truth if known)
  const int panel = 420;
  cv::Mat img(panel + 20, 3 * panel, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawPanel(img, {0, 0, panel, panel}, gt_.empty() ? "ground truth: none" : "ground truth", gt_, {}, {},
            cv::Scalar(40, 150, 40));
  DrawPanel(img, {panel, 0, panel, panel}, odometry_.empty() ? "odometry: none" : "raw odometry", odometry_, {}, {},
            cv::Scalar(40, 40, 210));
  std::vector<Eigen::Vector2d> nodes;
  for (const Experience& e : em.experiences()) nodes.push_back(aligned ? to_gt.Apply({e.pose.x, e.pose.y}) : Eigen::Vector2d(e.pose.x, e.pose.y));
  std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> edges;
  for (const ExperienceLink& l : em.links()) edges.emplace_back(nodes[size_t(l.from)], nodes[size_t(l.to)]);
  DrawPanel(img, {2 * panel, 0, panel, panel},
            aligned ? "experience map (aligned to ground truth)" : "experience map", {}, edges, nodes,
            cv::Scalar(200, 90, 30));
  cv::putText(img, cv::format("%zu experiences, %zu links, %d loop closures, %d view cells", em.experiences().size(),
                              em.links().size(), loop_closures_, vc.size()),
              {6, panel + 14}, cv::FONT_HERSHEY_SIMPLEX, 0.45, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  WritePngAtomically(dir_ / "map.png", img);

  // The streamed files last: complete, then renamed into place.
  frames_.Commit();
  trajectory_.Commit();
  return summary;
}

}  // namespace lslam
