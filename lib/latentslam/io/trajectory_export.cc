#include "latentslam/io/trajectory_export.h"

#include <fmt/format.h>

#include <cmath>

#include "latentslam/util/atomic_file.h"

namespace lslam {

void WriteTum(const std::filesystem::path& path, const std::vector<StampedPose>& poses) {
  std::string text = "# timestamp tx ty tz qx qy qz qw\n";
  for (const auto& p : poses) {
    // A rotation about z by yaw: q = (0, 0, sin(yaw/2), cos(yaw/2)).
    text += fmt::format("{:.6f} {:.6f} {:.6f} {:.6f} 0 0 {:.9f} {:.9f}\n", p.t, p.x, p.y, p.z, std::sin(p.yaw / 2),
                        std::cos(p.yaw / 2));
  }
  WriteFileAtomically(path, text);
}

void WriteKitti(const std::filesystem::path& path, const std::vector<StampedPose>& poses) {
  std::string text;
  for (const auto& p : poses) {
    const double c = std::cos(p.yaw), s = std::sin(p.yaw);
    text += fmt::format("{:.9f} {:.9f} 0 {:.6f} {:.9f} {:.9f} 0 {:.6f} 0 0 1 {:.6f}\n", c, -s, p.x, s, c, p.y, p.z);
  }
  WriteFileAtomically(path, text);
}

void WriteG2o(const std::filesystem::path& path, const ExperienceMap& map) {
  std::string text;
  const auto& exps = map.experiences();
  for (size_t i = 0; i < exps.size(); ++i) {
    text += fmt::format("VERTEX_SE2 {} {:.6f} {:.6f} {:.6f}\n", i, exps[i].pose.x, exps[i].pose.y, exps[i].pose.yaw);
  }
  for (const auto& l : map.links()) {
    const Motion step = LinkStep(l);
    const double w = map.LinkWeight(l);
    text += fmt::format("EDGE_SE2 {} {} {:.6f} {:.6f} {:.6f} {:g} 0 0 {:g} 0 {:g}\n", l.from, l.to, step.forward_m,
                        step.left_m, step.yaw_rad, w, w, w);
  }
  WriteFileAtomically(path, text);
}

}  // namespace lslam
