// The config of the SLAM runtime (lslam-run's config file): it only composes the components'
// own options, each declared beside its component. Defaults are OpenRatSLAM's (Ball et al. 2013)
// and the LatentSLAM papers' (see shared/docs/REFERENCE.md).
#pragma once

#include <string>

#include "latentslam/slam/experience_map.h"
#include "latentslam/slam/latent_view_cells.h"
#include "latentslam/slam/odometry_filter.h"
#include "latentslam/slam/pose_cells.h"
#include "latentslam/slam/template_view_cells.h"
#include "latentslam/slam/view_cell_kind.h"
#include "latentslam/slam/visual_odometry.h"
#include "latentslam/util/config.h"

namespace lslam {

// Which view cells run, and the options of both kinds. The config keys stay flat under
// view_cells (latent_threshold, template_threshold, template_width, ...).
// How the latent cells' posterior step runs: native (oneDNN primitives from the archive's
// weights, checked against libtorch at load), native_bf16 (the same with the encoder in bf16,
// where the CPU has bf16 kernels; docs/BENCHMARKS.md) or libtorch (the archive's TorchScript code).
enum class PosteriorStep { kNative, kNativeBf16, kLibtorch };
inline const config::Names<PosteriorStep> kPosteriorStepNames = {{PosteriorStep::kNative, "native"},
                                                                 {PosteriorStep::kNativeBf16, "native_bf16"},
                                                                 {PosteriorStep::kLibtorch, "libtorch"}};

struct ViewCellConfig {
  ViewCellKind kind = ViewCellKind::kLatent;
  PosteriorStep posterior = PosteriorStep::kNative;
  LatentViewCellOptions latent;
  TemplateViewCellOptions templates;
};

struct SlamConfig {
  ViewCellConfig view_cells;
  PoseCellOptions pose_cells;
  ExperienceMapOptions experience_map;
  OdometryOptions odometry;
  VisualOdometryOptions visual_odometry;
};

template <class V>
void VisitFields(V& v, ViewCellConfig& o) {
  v("kind", o.kind, kViewCellKindNames);
  v("posterior", o.posterior, kPosteriorStepNames);
  v("latent_threshold", o.latent.threshold, config::Between(0, 2));
  v("latent_max_uncertainty", o.latent.max_uncertainty, config::Between(0, 1e6));
  v("latent_search", o.latent.index.search, kCellSearchNames);
  v("latent_hnsw_m", o.latent.index.hnsw_m, config::Between(2, 256));
  v("latent_hnsw_ef_construction", o.latent.index.hnsw_ef_construction, config::Between(1, 100000));
  v("latent_hnsw_ef", o.latent.index.hnsw_ef, config::Between(1, 100000000));
  v("template_threshold", o.templates.threshold, config::Between(0, 1));
  v("template_width", o.templates.width, config::Between(1, 1024));
  v("template_height", o.templates.height, config::Between(1, 1024));
  v("shift_match", o.templates.shift_match, config::Between(0, 511));
  v("step_match", o.templates.step_match, config::Between(1, 64));
  v("template_normalisation", o.templates.normalisation, config::Between(0, 1));
}

inline void CheckFields(const config::Reader& r, const ViewCellConfig& o) {
  if (2 * o.templates.shift_match >= o.templates.width) {
    r.Fail(r.Child("shift_match"), std::to_string(o.templates.shift_match) + " leaves no overlap: template_width (" +
                                       std::to_string(o.templates.width) + ") must exceed 2 * shift_match");
  }
}
template <class V>
void VisitFields(V& v, SlamConfig& c) {
  v("view_cells", c.view_cells);
  v("pose_cells", c.pose_cells);
  v("experience_map", c.experience_map);
  v("odometry", c.odometry);
  v("visual_odometry", c.visual_odometry);
}

// The match threshold of the configured kind.
inline double MatchThreshold(const ViewCellConfig& c) {
  return c.kind == ViewCellKind::kLatent ? c.latent.threshold : c.templates.threshold;
}

}  // namespace lslam
