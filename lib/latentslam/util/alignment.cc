#include "latentslam/util/alignment.h"

#include <Eigen/Geometry>

#include <cmath>
#include <stdexcept>

namespace lslam {

Similarity2 Align(const std::vector<Eigen::Vector2d>& from, const std::vector<Eigen::Vector2d>& to, Alignment kind) {
  if (from.size() != to.size() || from.size() < 2) {
    throw std::invalid_argument("Align needs two tracks of the same length >= 2");
  }
  Eigen::MatrixXd a(2, long(from.size())), b(2, long(to.size()));
  for (size_t i = 0; i < from.size(); ++i) {
    a.col(long(i)) = from[i];
    b.col(long(i)) = to[i];
  }
  const Eigen::MatrixXd m = Eigen::umeyama(a, b, /*with_scaling=*/kind == Alignment::kSimilarity);
  Similarity2 t;
  const Eigen::Matrix2d sr = m.topLeftCorner<2, 2>();
  t.scale = kind == Alignment::kSimilarity ? std::sqrt(std::abs(sr.determinant())) : 1.0;
  t.rotation = t.scale > 0 ? Eigen::Matrix2d(sr / t.scale) : Eigen::Matrix2d::Identity();
  t.translation = m.topRightCorner<2, 1>();
  return t;
}

AlignmentError ResidualError(const Similarity2& t, const std::vector<Eigen::Vector2d>& from,
                             const std::vector<Eigen::Vector2d>& to) {
  AlignmentError e;
  for (size_t i = 0; i < from.size(); ++i) {
    const double d = (t.Apply(from[i]) - to[i]).norm();
    e.rms += d * d;
    e.max = std::max(e.max, d);
  }
  e.rms = from.empty() ? 0 : std::sqrt(e.rms / double(from.size()));
  return e;
}

TrackAlignment AlignTrack(const std::vector<Eigen::Vector2d>& track, const std::vector<Eigen::Vector2d>& truth,
                          Alignment kind) {
  TrackAlignment a;
  a.transform = Align(track, truth, kind);
  a.error = ResidualError(a.transform, track, truth);
  return a;
}

}  // namespace lslam
