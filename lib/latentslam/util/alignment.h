// The best 2-D similarity (scale, rotation, translation) taking one track onto another
// (Umeyama 1991, via Eigen), and the error left after it.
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

// Least-squares similarity with from[i] -> to[i]; `from` and `to` have the same length >= 2.
Similarity2 AlignSimilarity(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to);

// RMS and max distance between T(from[i]) and to[i].
AlignmentError ResidualError(const Similarity2& t, const std::vector<Eigen::Vector2d>& from,
                             const std::vector<Eigen::Vector2d>& to);

}  // namespace lslam
