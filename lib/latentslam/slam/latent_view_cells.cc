#include "latentslam/slam/latent_view_cells.h"

#include <Eigen/Core>

#include <cmath>
#include <string>

#include "latentslam/util/errors.h"

namespace lslam {

LatentViewCells::LatentViewCells(const LatentViewCellOptions& options, DescriptorProvider& provider)
    : options_(options), provider_(provider), dim_(provider.size()), query_(size_t(provider.size())) {
  Reserve(1024);
}

void LatentViewCells::Reserve(int cells) {
  cells_.reserve(size_t(cells) * size_t(dim_));
  scores_.reserve(size_t(cells));
}

void LatentViewCells::Restore(const float* descriptor) {
  Eigen::Map<const Eigen::VectorXf> d(descriptor, dim_);
  const float norm = d.norm();
  for (int k = 0; k < dim_; ++k) cells_.push_back(norm > 0 ? descriptor[k] / norm : descriptor[k]);
  ++count_;
}

ViewCellMatch LatentViewCells::Observe(const FrameView& frame) {
  const float* descriptor = provider_.Encode(frame);
  if (options_.max_uncertainty > 0 && viewed_) {
    if (const float* u = provider_.uncertainty()) {
      if (Eigen::Map<const Eigen::VectorXf>(u, dim_).mean() > options_.max_uncertainty) {
        ++observed_;
        return {};  // no view
      }
    }
  }
  viewed_ = true;
  return ObserveDescriptor(descriptor);
}

ViewCellMatch LatentViewCells::ObserveDescriptor(const float* descriptor) {
  using Matrix = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  Eigen::Map<Eigen::VectorXf> q(query_.data(), dim_);
  q = Eigen::Map<const Eigen::VectorXf>(descriptor, dim_);
  // A NaN or Inf would make every frame a new cell and fill map.json with nulls: refuse it.
  if (!q.allFinite()) {
    throw DataError(provider_.name() + ": the descriptor of frame " + std::to_string(observed_) +
                    " holds NaN or Inf (the model's output is not finite)");
  }
  ++observed_;
  const float norm = q.norm();
  if (norm > 0) q /= norm;

  ViewCellMatch m;
  if (count_ > 0) {
    scores_.resize(size_t(count_));
    Eigen::Map<Eigen::VectorXf> scores(scores_.data(), count_);
    scores.noalias() = Eigen::Map<const Matrix>(cells_.data(), count_, dim_) * q;  // cosines
    Eigen::Index best = 0;
    const float best_cos = scores.maxCoeff(&best);
    m.best_cell = int(best);
    m.best_distance = 1.0 - double(best_cos);
  }
  if (m.best_cell >= 0 && m.best_distance <= options_.threshold) {
    m.cell = m.best_cell;
  } else {
    cells_.insert(cells_.end(), query_.begin(), query_.end());
    m.cell = count_++;
    m.created = true;
  }
  return m;
}

}  // namespace lslam
