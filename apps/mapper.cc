#include "mapper.h"

#include <spdlog/spdlog.h>

#include "latentslam/infer/torch_threads.h"
#include "latentslam/io/map_file.h"
#include "latentslam/slam/slam_config.h"
#include "latentslam/util/errors.h"

namespace lslam::app {

Mapper::Mapper(const MapperOptions& o) : load_map_(o.load_map) {
  config::Document doc;
  config_ = config::Load<SlamConfig>(o.config, o.sets, &doc);
  // The model's calibration fills the view-cell keys the config leaves out, before it is resolved.
  cells_ = MakeViewCells(config_, doc, o.model, o.action_names, o.source, o.frames);
  const PoseCellGrid grid{config_.pose_cells.dim_xy, config_.pose_cells.dim_th};
  if (!o.load_map.empty()) saved_ = ReadMapFile(o.load_map, &grid);
  resolved_ = config::ToJson(config_);
  runtime_.emplace(config_, std::move(cells_.cells));
  if (saved_) {
    runtime_->Restore(*saved_);
    spdlog::info("continuing from {}: {} view cells, {} experiences, {} links", o.load_map, saved_->view_cells(),
                 saved_->experiences.size(), saved_->links.size());
  }
  loop_.emplace(*runtime_, config_.visual_odometry);
}

void Mapper::StartOutputs(const std::string& dir) { output_.emplace(dir, resolved_); }

void Mapper::Record(const Frame& frame, const FrameResult& r) {
  if (!output_) return;
  FrameRecord record{frame.index, frame.timestamp, frame.odometry, std::nullopt, frame.rgb};
  if (frame.groundtruth && frame.groundtruth->size() >= 4) record.groundtruth = frame.groundtruth->head<4>();
  output_->Add(record, r);
}

FrameResult Mapper::Map(const Frame& frame) {
  const FrameResult r = loop_->Process(frame);
  Record(frame, r);
  return r;
}

void Mapper::SaveMap() {
  if (!output_) throw ConfigError("no output folder to save the map into");
  output_->SaveMap(*runtime_);
}

nlohmann::json Mapper::Finish(nlohmann::json extra) {
  if (!output_) throw ConfigError("no output folder to write the run into");
  extra["view_cells_kind"] = Name(config_.view_cells.kind);
  extra["inference_threads"] = infer::TorchThreads();
  if (saved_) {  // the cells and experiences the run started with (lslam-eval)
    extra["loaded_map"] = {{"path", load_map_},
                           {"view_cells", saved_->view_cells()},
                           {"experiences", saved_->experiences.size()},
                           {"links", saved_->links.size()}};
  }
  if (cells_.posterior) extra["model"] = cells_.model, extra["posterior_step"] = cells_.posterior->info().backend;
  return output_->Finish(*runtime_, extra);
}

}  // namespace lslam::app
