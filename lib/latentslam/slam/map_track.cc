#include "latentslam/slam/map_track.h"

#include <stdexcept>
#include <string>

namespace lslam {

std::vector<Pose2> FinalMapTrack(const std::vector<Experience>& experiences,
                                 const std::vector<int>& experience_of_frame,
                                 const std::vector<Pose2>& offset_of_frame) {
  if (experience_of_frame.size() != offset_of_frame.size()) {
    throw std::invalid_argument("FinalMapTrack: " + std::to_string(experience_of_frame.size()) + " experiences for " +
                                std::to_string(offset_of_frame.size()) + " offsets");
  }
  std::vector<Pose2> track;
  track.reserve(experience_of_frame.size());
  for (size_t i = 0; i < experience_of_frame.size(); ++i) {
    const int e = experience_of_frame[i];
    if (e < 0 || size_t(e) >= experiences.size()) {
      throw std::out_of_range("FinalMapTrack: frame " + std::to_string(i) + " at experience " + std::to_string(e) +
                              " of " + std::to_string(experiences.size()));
    }
    const Pose2& o = offset_of_frame[i];
    track.push_back(Apply(experiences[size_t(e)].pose, Motion{o.x, o.y, o.yaw}));
  }
  return track;
}

std::vector<Eigen::Vector2d> Positions(const std::vector<Pose2>& poses) {
  std::vector<Eigen::Vector2d> out;
  out.reserve(poses.size());
  for (const Pose2& p : poses) out.emplace_back(p.x, p.y);
  return out;
}

}  // namespace lslam
