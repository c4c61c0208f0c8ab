#include "latentslam/train/compute_format.h"

#include <ATen/autocast_mode.h>

namespace lslam::train {

void ApplyMemoryFormat(StateSpaceModel& model, ConvLayout layout) {
  const auto format =
      layout == ConvLayout::kChannelsLast ? at::MemoryFormat::ChannelsLast : at::MemoryFormat::Contiguous;
  torch::NoGradGuard no_grad;
  for (auto& p : model->parameters()) {
    if (p.dim() == 4) p.set_data(p.contiguous(format));
  }
}

PrecisionScope::PrecisionScope(ForwardPrecision precision) : enabled_(precision == ForwardPrecision::kBf16) {
  if (!enabled_) return;
  was_enabled_ = at::autocast::is_cpu_enabled();
  was_dtype_ = at::autocast::get_autocast_cpu_dtype();
  at::autocast::set_cpu_enabled(true);
  at::autocast::set_autocast_cpu_dtype(at::kBFloat16);
  at::autocast::increment_nesting();
}

PrecisionScope::~PrecisionScope() {
  if (!enabled_) return;
  // The cast weights are cached for the scope; the optimiser changes the weights after it.
  if (at::autocast::decrement_nesting() == 0) at::autocast::clear_cache();
  at::autocast::set_cpu_enabled(was_enabled_);
  at::autocast::set_autocast_cpu_dtype(was_dtype_);
}

}  // namespace lslam::train
