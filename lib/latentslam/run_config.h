// The config of lslam-run: view cells, pose cells, experience map and odometry handling.
// Defaults are OpenRatSLAM's (Ball et al. 2013) and the LatentSLAM papers' (see
// shared/docs/REFERENCE.md); the components take these structs as their options.
#pragma once

#include <string>

#include "latentslam/config.h"

namespace lslam {

struct ViewCellOptions {
  std::string kind = "latent";   // latent | template
  // Latent cells: a frame matches a cell when the cosine distance 1 - cos(descriptor, cell) is
  // at most this. Template cells (RatSLAM's pixel baseline): mean absolute difference of the
  // intensity profile under horizontal shifts. Both defaults were tuned for the shipped model on
  // a lab-test flight with another seed than the test's (--seed 200; docs/runtime.md); the
  // papers' values (0.09-0.10 latent, OpenRatSLAM's 0.03) merge the look-alike aisles here.
  double latent_threshold = 0.02;
  double template_threshold = 0.01;
  int template_width = 60;
  int template_height = 10;
  int shift_match = 25;
  int step_match = 5;
  // 0: templates are plain intensities in [0, 1]; else each is scaled so its mean is this
  // value, clipped to [0, 1] (OpenRatSLAM's vt_normalisation; evens out exposure).
  double template_normalisation = 0.0;
};

struct PoseCellOptions {
  int dim_xy = 21;
  int dim_th = 36;
  int excite_kernel = 7;
  double excite_var = 1.0;
  int inhibit_kernel = 5;
  double inhibit_var = 2.0;
  double global_inhibition = 0.00002;
  double view_injection = 0.15;
  double cell_size_m = 1.0;
  // A view cell active on consecutive frames injects less each time: its decay grows by
  // view_decay per repeat and recovers by view_restore per frame (OpenRatSLAM vt_active_decay,
  // pc_vt_restore). The newest view_recent cells inject nothing: they mark where we are anyway.
  double view_decay = 1.0;
  double view_restore = 0.05;
  int view_recent = 10;
};

struct ExperienceMapOptions {
  double delta_pc_threshold = 2.0;
  double correction = 0.5;
  int relaxation_loops = 10;
  // OpenRatSLAM relaxes every frame (once the graph has a loop); false relaxes only on the
  // frames that close a loop.
  bool relax_every_frame = true;
};

struct OdometryOptions {
  // A step longer than this (m) or a jump to within reset_radius of the origin from further
  // away is treated as a tracking reset and bridged rather than integrated.
  double max_step_m = 0.5;
  double reset_radius_m = 0.05;
  std::string bridge = "still";   // still | actions
};

// A rectangle of the image, as fractions of its width and height (x from the left, y from the
// top).
struct ImageRegion {
  double x_min = 0.0;
  double x_max = 1.0;
  double y_min = 0.0;
  double y_max = 1.0;
};

// RatSLAM's visual odometry, for sources without odometry (OpenRatSLAM visual_odometry): the
// column-mean intensity profiles of two regions, each compared with the previous frame's under
// horizontal shifts of up to max_shift_px. The rotation region's best shift gives the turn
// (shift * field_of_view_deg / image width), the translation region's best mean absolute
// difference the forward step (translation_scale_m * difference, at most max_translation_m).
// Per frame, not per second. Defaults: the whole image for both, the synthetic lab camera's
// 70 degree field of view, OpenRatSLAM's 40-pixel search, and a scale fitted to synthetic lab
// flights (0.08 m per frame at a typical difference of 0.01), capped at 2 m/s at 10 fps.
struct VisualOdometryOptions {
  ImageRegion rotation_region;
  ImageRegion translation_region;
  double field_of_view_deg = 70.0;
  int max_shift_px = 40;
  double translation_scale_m = 8.0;
  double max_translation_m = 0.2;
};

struct RunConfig {
  ViewCellOptions view_cells;
  PoseCellOptions pose_cells;
  ExperienceMapOptions experience_map;
  OdometryOptions odometry;
  VisualOdometryOptions visual_odometry;
};

template <class V>
void Describe(V& v, ViewCellOptions& o) {
  v("kind", o.kind, config::OneOf{{"latent", "template"}});
  v("latent_threshold", o.latent_threshold, config::Between(0, 2));
  v("template_threshold", o.template_threshold, config::Between(0, 1));
  v("template_width", o.template_width, config::AtLeast(1));
  v("template_height", o.template_height, config::AtLeast(1));
  v("shift_match", o.shift_match, config::AtLeast(0));
  v("step_match", o.step_match, config::AtLeast(1));
  v("template_normalisation", o.template_normalisation, config::Between(0, 1));
}

template <class V>
void Describe(V& v, PoseCellOptions& o) {
  v("dim_xy", o.dim_xy, config::AtLeast(3));
  v("dim_th", o.dim_th, config::AtLeast(3));
  v("excite_kernel", o.excite_kernel, config::AtLeast(1));
  v("excite_var", o.excite_var, config::AtLeast(0));
  v("inhibit_kernel", o.inhibit_kernel, config::AtLeast(1));
  v("inhibit_var", o.inhibit_var, config::AtLeast(0));
  v("global_inhibition", o.global_inhibition, config::AtLeast(0));
  v("view_injection", o.view_injection, config::AtLeast(0));
  v("cell_size_m", o.cell_size_m, config::AtLeast(1e-6));
  v("view_decay", o.view_decay, config::AtLeast(0));
  v("view_restore", o.view_restore, config::AtLeast(0));
  v("view_recent", o.view_recent, config::AtLeast(0));
}

template <class V>
void Describe(V& v, ExperienceMapOptions& o) {
  v("delta_pc_threshold", o.delta_pc_threshold, config::AtLeast(0));
  v("correction", o.correction, config::Between(0, 1));
  v("relaxation_loops", o.relaxation_loops, config::AtLeast(0));
  v("relax_every_frame", o.relax_every_frame);
}

template <class V>
void Describe(V& v, OdometryOptions& o) {
  v("max_step_m", o.max_step_m, config::AtLeast(0));
  v("reset_radius_m", o.reset_radius_m, config::AtLeast(0));
  v("bridge", o.bridge, config::OneOf{{"still", "actions"}});
}

template <class V>
void Describe(V& v, ImageRegion& o) {
  v("x_min", o.x_min, config::Between(0, 1));
  v("x_max", o.x_max, config::Between(0, 1));
  v("y_min", o.y_min, config::Between(0, 1));
  v("y_max", o.y_max, config::Between(0, 1));
}

template <class V>
void Describe(V& v, VisualOdometryOptions& o) {
  v("rotation_region", o.rotation_region);
  v("translation_region", o.translation_region);
  v("field_of_view_deg", o.field_of_view_deg, config::Between(1, 360));
  v("max_shift_px", o.max_shift_px, config::AtLeast(0));
  v("translation_scale_m", o.translation_scale_m, config::AtLeast(0));
  v("max_translation_m", o.max_translation_m, config::AtLeast(0));
}

template <class V>
void Describe(V& v, RunConfig& c) {
  v("view_cells", c.view_cells);
  v("pose_cells", c.pose_cells);
  v("experience_map", c.experience_map);
  v("odometry", c.odometry);
  v("visual_odometry", c.visual_odometry);
}

}  // namespace lslam
