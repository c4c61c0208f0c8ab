#include "latentslam/io/map_figure.h"

#include <algorithm>
#include <cmath>

#include "latentslam/util/plot.h"

namespace lslam {
namespace {

plot::Point P(const Eigen::Vector2d& p) { return {p.x(), p.y()}; }

// The points of `v` at `indices` (those it has).
std::vector<plot::Point> At(const std::vector<Eigen::Vector2d>& v, const std::vector<size_t>& indices) {
  std::vector<plot::Point> out;
  for (const size_t i : indices) {
    if (i < v.size()) out.push_back(P(v[i]));
  }
  return out;
}

// One panel: a metric axes in the figure's i-th third.
plot::Axes& Panel(plot::Figure& fig, int i, int width, int height, const std::string& title) {
  plot::Axes& ax = fig.AddAxes(plot::DataArea({i * width, 24, width, height}));
  return ax.SetEqualAspect(true).SetTitle(title).SetXLabel("x (m)").SetYLabel("y (m)");
}

}  // namespace

void WriteMapFigure(const MapFigure& f, const std::filesystem::path& png) {
  constexpr int kPanel = 460, kHeight = 560;
  plot::Figure fig(3 * kPanel, kHeight + 52);
  fig.SetTitle("ground truth | raw odometry | experience map");
  fig.AddNote(f.note);
  const auto& truth = f.truth;
  const auto& raw = f.raw;
  const auto& nodes = f.experiences;
  const auto& loop_frames = f.loop_frames;
  const auto& reset_frames = f.reset_frames;
  // Resets as where the odometry was just before it jumped back to its origin.
  std::vector<size_t> before_reset;
  for (const size_t frame : reset_frames) before_reset.push_back(frame > 0 ? frame - 1 : frame);

  plot::Axes& gt = Panel(fig, 0, kPanel, kHeight, truth.empty() ? "ground truth: none" : "ground truth");
  std::vector<plot::Point> track;
  for (const auto& p : truth) track.push_back(P(p));
  gt.Line(track, plot::kGreen, 2, "flown path");
  if (!track.empty()) gt.Markers({track.front()}, plot::kBlack, plot::Marker::kSquare, 6, "start");
  const std::string loops = " (" + std::to_string(loop_frames.size()) + ")";
  const std::string resets = " (" + std::to_string(reset_frames.size()) + ")";
  gt.Markers(At(truth, loop_frames), plot::kPurple, plot::Marker::kCircle, 6, "loop closure" + loops);
  gt.Markers(At(truth, before_reset), plot::kRed, plot::Marker::kCross, 6, "odometry reset" + resets);

  plot::Axes& odo = Panel(fig, 1, kPanel, kHeight, raw.empty() ? "raw odometry: none" : "raw odometry");
  track.clear();
  for (size_t i = 0; i < raw.size(); ++i) {
    // No line across a reset: the jump back to the origin is not a path.
    if (std::binary_search(reset_frames.begin(), reset_frames.end(), i)) track.push_back({NAN, NAN});
    track.push_back(P(raw[i]));
  }
  odo.Line(track, plot::kRed, 1, "odometry");
  if (!raw.empty()) odo.Markers({P(raw.front())}, plot::kBlack, plot::Marker::kSquare, 6, "start");
  odo.Markers(At(raw, before_reset), plot::kRed, plot::Marker::kCross, 6, "reset (lost here)" + resets);

  plot::Axes& map =
      Panel(fig, 2, kPanel, kHeight, f.aligned ? "experience map (aligned to ground truth)" : "experience map");
  std::vector<std::pair<plot::Point, plot::Point>> links;
  for (const auto& [from, to] : f.links) links.emplace_back(P(nodes[size_t(from)]), P(nodes[size_t(to)]));
  std::vector<size_t> closed;  // the experiences loops closed onto
  for (const size_t frame : loop_frames) closed.push_back(size_t(f.experience_of_frame[frame]));
  std::vector<size_t> first;
  if (!f.experience_of_frame.empty()) first.push_back(size_t(f.experience_of_frame.front()));
  map.Segments(links, plot::kGray, 1, "link");
  std::vector<plot::Point> all;
  for (const auto& n : nodes) all.push_back(P(n));
  map.Markers(all, plot::kBlue, plot::Marker::kDot, 2, "experience");
  map.Markers(At(nodes, first), plot::kBlack, plot::Marker::kSquare, 6, "start");
  map.Markers(At(nodes, closed), plot::kPurple, plot::Marker::kCircle, 6, "loop closed onto" + loops);
  fig.Save(png);
}

}  // namespace lslam
