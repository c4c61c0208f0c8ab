#include "latentslam/slam/latent_view_cells.h"

#include <Eigen/Core>

#include <cmath>
#include <string>

#include "latentslam/util/errors.h"

namespace lslam {

LatentViewCells::LatentViewCells(const LatentViewCellOptions& options, DescriptorProvider& provider)
    : options_(options),
      provider_(provider),
      dim_(provider.size()),
      cells_(provider.size(), options.index),
      query_(size_t(provider.size())) {
  Reserve(1024);
}

void LatentViewCells::Reserve(int cells) { cells_.Reserve(cells); }

void LatentViewCells::Restore(const float* descriptor) {
  Eigen::Map<Eigen::VectorXf> q(query_.data(), dim_);
  q = Eigen::Map<const Eigen::VectorXf>(descriptor, dim_);
  const float norm = q.norm();
  if (norm > 0) q /= norm;
  cells_.Add(query_.data());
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
  if (const CellIndex::Nearest nearest = cells_.Find(query_.data()); nearest.cell >= 0) {
    m.best_cell = nearest.cell;
    m.best_distance = 1.0 - double(nearest.cosine);
  }
  if (m.best_cell >= 0 && m.best_distance <= options_.threshold) {
    m.cell = m.best_cell;
  } else {
    m.cell = cells_.size();
    m.created = true;
    cells_.Add(query_.data());
  }
  return m;
}

}  // namespace lslam
