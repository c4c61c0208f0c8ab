// RatSLAM's pixel-template view cells, the baseline the latent descriptors are compared with
// (OpenRatSLAM's local view match, non-panoramic): a frame becomes a small grayscale intensity
// profile (width x height, in [0, 1]), compared with every stored template
// under horizontal shifts of up to shift_match columns (in steps of step_match) by mean absolute
// difference over the columns that stay in view; above `threshold` it is a new cell.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "latentslam/slam/view_cells.h"

namespace lslam {

struct TemplateViewCellOptions {
  // Mean absolute intensity difference at which a frame is a new cell. Chosen by
  // tools/experiments/tune.sh on the tuning flights (docs/RESULTS.md); OpenRatSLAM's 0.03 merges
  // the look-alike aisles here.
  double threshold = 0.01;
  int width = 60;
  int height = 10;
  int shift_match = 25;
  int step_match = 5;
  // 0: templates are plain intensities in [0, 1]; else each is scaled so its mean is this
  // value, clipped to [0, 1] (OpenRatSLAM's vt_normalisation; evens out exposure).
  double normalisation = 0.0;
};

// The template cells' budget as a whole, in stored values (cells x width x height): a map.json
// takes about 20 bytes a value and writing it about 70 at its peak, so 2^24 values keep a run
// within about 1 GB (1024 x 1024 templates took 2.8 GB over 40 frames).
inline constexpr double kMaxTemplateValues = 16777216;

// Throws ConfigError "<origin>: view_cells.template_width, view_cells.template_height: ..." when
// `cells` templates of `options`' size (at most one a frame) exceed kMaxTemplateValues.
void CheckTemplateBudget(const TemplateViewCellOptions& options, double cells, const std::string& origin);

class TemplateViewCells : public ViewCells {
 public:
  // Throws std::invalid_argument when 2 * shift_match leaves no column to compare.
  explicit TemplateViewCells(const TemplateViewCellOptions& options);

  // One frame: RGB, 8 bits per channel, rows of width * 3 bytes.
  ViewCellMatch Observe(const std::uint8_t* rgb, int width, int height);

  ViewCellMatch Observe(const FrameView& f) override { return Observe(f.rgb, f.width, f.height); }
  int size() const override { return count_; }
  int descriptor_size() const override { return static_cast<int>(cells_); }
  const float* descriptor(int id) const override { return cell(id); }
  void Restore(const float* descriptor) override {
    templates_.insert(templates_.end(), descriptor, descriptor + cells_);
    ++count_;
  }
  // Template `id` (height rows of width values), and the last frame's profile.
  const float* cell(int id) const { return templates_.data() + static_cast<size_t>(id) * cells_; }
  const std::vector<float>& profile() const { return profile_; }

 private:
  void MakeProfile(const std::uint8_t* rgb, int width, int height);
  // Best mean absolute difference of profile_ against template `t` over the shifts; gives up
  // (returning something > bound) once the sum exceeds bound * compared cells.
  double Compare(const float* t, double bound) const;

  TemplateViewCellOptions options_;
  int w_ = 0;
  int h_ = 0;
  size_t cells_ = 0;  // w_ * h_
  int count_ = 0;
  std::vector<std::uint8_t> gray_;
  std::vector<float> gray_f_;
  std::vector<float> profile_;
  std::vector<float> templates_;  // count_ templates, back to back
};

}  // namespace lslam
