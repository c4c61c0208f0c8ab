// The view cells a run asks for, shared by lslam-run and lslam-ros: latent cells over the
// TorchScript posterior (the shipped model unless one is given), checked against the source's
// commands, or RatSLAM's pixel templates. Wiring only.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "latentslam/infer/posterior_filter.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/slam/view_cells.h"

namespace lslam::app {

struct ViewCellsSetup {
  std::string model;                                  // the model used ("" for templates)
  std::unique_ptr<infer::PosteriorFilter> posterior;  // the latent cells' descriptor provider
  std::unique_ptr<ViewCells> cells;
};

// `action_names` and `source` are the source's (empty names: it gives no commands). `frames` is
// how many frames the run may see (0: not known, a live source): template cells are held to
// their budget over that many (CheckTemplateBudget; a ConfigError naming where the template
// size came from in `doc`). A model with a calibration in its metadata sets
// view_cells.latent_threshold and latent_max_uncertainty in `config` where `doc` (the config file
// and the --set overrides) does not.
ViewCellsSetup MakeViewCells(SlamConfig& config, const config::Document& doc, const std::string& model,
                             const std::vector<std::string>& action_names, const std::string& source,
                             int64_t frames = 0);

}  // namespace lslam::app
