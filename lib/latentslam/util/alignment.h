// The best 2-D rigid motion (rotation, translation) or similarity (also a scale) taking one track
// onto another (Umeyama 1991, via Eigen), and the error left after it.
//
// Maps are scored after the rigid one: their odometry is metric, and a similarity lets a map
// whose shape is lost score like a point at the track's centroid (the best scale tends to 0),
// no worse than the spread of the ground truth, however wrong the map is.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace lslam {

struct Similarity2 {
  double scale = 1;
  Eigen::Matrix2d rotation = Eigen::Matrix2d::Identity();
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  Eigen::Vector2d Apply(const Eigen::Vector2d& p) const { return scale * rotation * p + translation; }
};

struct AlignmentError {
  double rms = 0;
  double max = 0;
};

enum class Alignment { kRigid, kSimilarity };

// The least-squares transform of that kind (scale 1 when rigid) with from[i] -> to[i]; `from`
// and `to` have the same length >= 2.
Similarity2 Align(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to, Alignment kind);

// RMS and max distance between T(from[i]) and to[i].
AlignmentError ResidualError(const Similarity2& t, const std::vector<Eigen::Vector2d>& from,
                             const std::vector<Eigen::Vector2d>& to);

// A track's error against the ground truth (point i against point i) after the best transform of
// that kind, and the transform: how lslam-run's summary and lslam-eval score maps and odometry.
struct TrackAlignment {
  Similarity2 transform;
  AlignmentError error;
};
TrackAlignment AlignTrack(const std::vector<Eigen::Vector2d>& track, const std::vector<Eigen::Vector2d>& truth,
                          Alignment kind);

}  // namespace lslam
